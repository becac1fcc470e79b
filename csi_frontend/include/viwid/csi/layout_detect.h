// Which antenna order (and mirror) of an array's geometry matches the CSI?
// From packets whose true bearing is known (a capture beside a known AP, or
// ground truth), every permutation of the configured antenna positions, each
// also mirrored about the array's x axis, is run through the CSI frontend and
// scored by the median absolute bearing error. What `viwid calibrate
// --detect-layout` reports.
//
// Why every permutation: a wrong order (CSI rows wired to other antennas than
// the configuration says) scrambles the bearings; a cyclic shift of a square
// looks like a mounting yaw, a reversed order like a mirrored array. Only a
// capture with known bearings tells them apart; the turn self-check
// (estimator/turn_consistency.h) sees mirrors and scrambles but not shifts.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "viwid/csi/array_geometry.h"
#include "viwid/csi/calibration.h"
#include "viwid/csi/calibration_estimate.h"
#include "viwid/csi/frontend.h"

namespace viwid::csi {

struct LayoutCandidate {
  // CSI row m is the configured geometry's antenna order[m] (y negated when
  // mirrored).
  std::vector<int> order;
  bool mirrored = false;
  std::vector<Eigen::Vector2d> positions;  // row m's position, array frame
  int bearings = 0;                        // frontend bearings scored
  double median_error_rad = 0.0;           // |bearing - truth|, front/back folded if ambiguous
  double p90_error_rad = 0.0;
  bool identity() const;                   // the configured order, not mirrored
};

struct LayoutDetection {
  std::string error;                 // non-empty: nothing was scored
  LayoutCandidate configured;        // the geometry as configured
  std::vector<LayoutCandidate> ranked;  // distinct geometries, best first
  int packets = 0;                   // packets with a known bearing used
};

// Up to this many antennas (8! orders would be 80640 runs).
constexpr int kMaxLayoutDetectAntennas = 6;

// Runs `samples` (time-ordered packets of one or more transmitters with the
// true bearing of each) through a Frontend with `options` for every
// candidate. Bearings are compared with the true bearing of the packet of
// their transmitter nearest to the bearing's time.
LayoutDetection DetectLayout(const ArrayGeometry& configured,
                             const std::vector<CalibrationSample>& samples,
                             const FrontendOptions& options,
                             const std::optional<Calibration>& calibration = std::nullopt);

}  // namespace viwid::csi
