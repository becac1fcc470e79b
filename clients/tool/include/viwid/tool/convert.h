// Between the tool's file types and the wire messages (viwid.v1).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>

#include "viwid/csi/types.h"
#include "viwid/tool/bearings_csv.h"
#include "viwid/tool/tum.h"
#include "viwid/v1/envelope.pb.h"
#include "viwid/v1/geometry.pb.h"

namespace viwid::tool {

void ToProto(const Eigen::Isometry3d& t, v1::Pose* pose);
// Normalizes the quaternion (the wire allows |q| within 1e-3 of 1).
Eigen::Isometry3d FromProto(const v1::Pose& pose);

v1::Envelope OdometryEnvelope(const StampedPose& pose, v1::OdometrySource source);
v1::Envelope BearingEnvelope(const CsvBearing& bearing);

// A CSI frontend packet as it travels on the wire: a standard subcarrier
// table when the indices are one (data tones or every FFT bin), else CUSTOM.
v1::CsiPacket CsiToProto(const csi::CsiPacket& packet);

// The sensor time of whatever the envelope carries; 0 when it is empty.
int64_t EnvelopeTime(const v1::Envelope& envelope);

// Parses "vio", "lio", "wheel", "other" (as the --odometry-source options say).
bool ParseOdometrySource(const std::string& name, v1::OdometrySource* out);

}  // namespace viwid::tool
