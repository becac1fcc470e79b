// Everything the Pipeline needs, as core option structs, and the translation
// from the daemon's protobuf configuration (config.proto) into them. The cores
// know no protobuf; this is where DaemonConfig is copied field by field.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "viwid/csi/array_geometry.h"
#include "viwid/csi/calibration.h"
#include "viwid/csi/frontend.h"
#include "viwid/daemon/time_ordering.h"
#include "viwid/estimator/options.h"
#include "viwid/v1/config.pb.h"

namespace viwid::daemon {

// The array as configured. A LINEAR array with spacing 0 ("half a
// wavelength") can only be built once the channel is known: the pipeline
// builds it from the first CSI packet's channel.
struct ArraySpec {
  enum class Layout { kSquare19mm, kLinear, kCustom };
  Layout layout = Layout::kSquare19mm;
  int num_antennas = 4;
  double linear_spacing_m = 0.0;  // kLinear: 0 = half wavelength of the first channel
  std::vector<Eigen::Vector2d> custom_xy;
  Eigen::Isometry3d body_T_array = Eigen::Isometry3d::Identity();
};

// Builds the geometry (with its mounting); `channel` is used only for a
// half-wavelength linear array. nullopt and *error when it cannot be built.
std::optional<csi::ArrayGeometry> BuildArrayGeometry(const ArraySpec& spec, int channel,
                                                     std::string* error);

struct PipelineOptions {
  est::EstimatorOptions estimator;
  csi::FrontendOptions frontend;
  ArraySpec array;
  std::optional<csi::Calibration> calibration;
  TimeOrderingOptions ordering;
  size_t reorder_capacity = 4096;  // CSI + bearings waiting for their release
  bool emit_bearings = true;       // hand frontend bearings out (debug topic)
};

// Copies DaemonConfig into PipelineOptions, loads the calibration file and
// checks that the array can be built. False with *error (naming the field or
// file) when the configuration cannot work.
bool MakePipelineOptions(const v1::DaemonConfig& config, PipelineOptions* out,
                         std::string* error);

// Array frame -> body frame from the mounting fields (roll about x, then pitch
// about y, then yaw about z: R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Isometry3d MountingTransform(const v1::ArrayConfig& array);

}  // namespace viwid::daemon
