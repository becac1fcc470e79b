// Translation between the wire API (viwid.v1 protobuf) and the core types of
// the estimator and the CSI frontend, which know no protobuf (DESIGN §2).
// Inputs are assumed to have passed the viwid_io validators.
#pragma once

#include <string>
#include <vector>

#include "viwid/csi/types.h"
#include "viwid/estimator/turn_consistency.h"
#include "viwid/estimator/types.h"
#include "viwid/v1/estimates.pb.h"
#include "viwid/v1/geometry.pb.h"
#include "viwid/v1/sensors.pb.h"
#include "viwid/v1/status.pb.h"

namespace viwid::daemon {

// Pose <-> Isometry3d. The quaternion is normalized (the validators allow
// |q| within 1e-3 of 1).
Eigen::Isometry3d ToIsometry(const v1::Pose& pose);
void ToProto(const Eigen::Isometry3d& t, v1::Pose* pose);

est::OdometrySample ToOdometrySample(const v1::Odometry& msg);
est::BearingMeasurement ToBearingMeasurement(const v1::Bearing& msg);

// CSI: resolves the subcarrier table into explicit indices. False with
// *error for a table the frontend does not know (the validators should have
// caught it; this is the second line of defence).
bool ToCsiPacket(const v1::CsiPacket& msg, csi::CsiPacket* out, std::string* error);

// A frontend bearing as the estimator takes it and as it is published.
est::BearingMeasurement ToBearingMeasurement(const csi::Bearing& b);
v1::Bearing ToProto(const csi::Bearing& b);

// The pose to publish for one odometry message; latency_ns is left 0 (the
// daemon fills it in at publish time).
v1::PoseEstimate ToProto(const est::PoseOutput& out, const v1::Pose& odometry_pose);

// AP map both ways. FromProto refuses (false, *error naming the AP) entries
// that are not finite, have a malformed covariance or identifier, or repeat an
// identifier; `max_aps` bounds the count.
void ToProto(const std::vector<est::ApEstimate>& aps, int64_t timestamp_ns, v1::ApMap* map);
bool FromProto(const v1::ApMap& map, size_t max_aps, std::vector<est::ApEstimate>* aps,
               std::string* error);

// The turn self-check's report as Status carries it.
void ToProto(const est::TurnConsistencyReport& report, v1::TurnConsistency* out);

}  // namespace viwid::daemon
