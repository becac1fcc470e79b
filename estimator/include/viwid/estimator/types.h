// Plain value types the estimator consumes and produces. No ZeroMQ, no
// protobuf: the daemon and the tools translate to and from these.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace viwid::est {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

// One odometry message: odom <- body at sensor time t_ns.
struct OdometrySample {
  int64_t t_ns = 0;
  Eigen::Isometry3d odom_T_body = Eigen::Isometry3d::Identity();
  // Covariance of the increment since the previous sample, in the previous
  // body frame, (x, y, z, rot_x, rot_y, rot_z). Unset: configured sigmas.
  std::optional<Matrix6d> increment_covariance;
};

// One bearing: direction towards the AP in the ARRAY frame (DESIGN §3).
struct BearingMeasurement {
  int64_t t_ns = 0;
  std::string ap_id;
  double azimuth_rad = 0.0;      // counter-clockwise from the array's +x, (-pi, pi]
  double sigma_rad = 0.0;        // 0 = configured default
  double rssi_dbm = 0.0;
  double quality = 0.0;          // 0..1, 0 = unknown
  bool front_back_ambiguous = false;  // linear array: true direction may be pi - azimuth
};

enum class ApState { kBuffering, kActive, kDormant };

// One AP's estimate, also the unit of the persistent map.
struct ApEstimate {
  std::string ap_id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();    // map frame, m
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // m^2
  uint64_t observations = 0;
  // Bearings refused by the gate in this session (not restored from a map file).
  uint64_t bearings_gated = 0;
  int64_t first_seen_ns = 0;
  int64_t last_seen_ns = 0;
  ApState state = ApState::kBuffering;
};

// The pose to publish for one odometry sample.
struct PoseOutput {
  int64_t t_ns = 0;
  Eigen::Isometry3d map_T_body = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d map_T_odom = Eigen::Isometry3d::Identity();
  // (x, y, z, rot_x, rot_y, rot_z) of the body-frame perturbation
  // map_T_body · Exp([ρ; θ]) (ρ m, θ rad full-angle rotation vector, both in
  // the body frame; pose_covariance.h). Unset = unknown: before the first
  // solve, after a failed one, for a refused sample, when the marginal is
  // rank deficient / not positive definite (counted in
  // EstimatorStats::pose_covariance_unavailable), or with
  // EstimatorOptions::pose_covariance off.
  std::optional<Matrix6d> covariance;
  bool initialized = false;      // false: odometry passed through (no estimate yet)
  bool wifi_corrected = false;   // APs constrain the current window
  bool degraded = false;         // last solve failed; last good state in use
  uint32_t num_aps = 0;
};

}  // namespace viwid::est
