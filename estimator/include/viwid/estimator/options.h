// Tunables of the estimator; mirrors viwid.v1.EstimatorConfig (proto/viwid/v1/
// config.proto documents each field and its default). The daemon copies the
// protobuf configuration into this struct; the library never sees protobuf.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>

namespace viwid::est {

enum class RobustLoss { kHuber, kCauchy, kTrivial };
enum class ApInitMethod { kRssiPeak, kTriangulation };
// What the keyframes' height and tilt follow (factors/vertical_factor.h).
enum class VerticalModel { kGround, kFollowOdometry, kGravityOnly, kFree };

struct EstimatorOptions {
  // Window.
  double window_s = 20.0;
  uint32_t max_keyframes = 0;  // 0 = bounded by window_s only
  // Keyframes.
  double keyframe_interval_s = 0.5;
  double keyframe_translation_m = 0.3;
  double keyframe_rotation_rad = 0.15;
  // Odometry noise model when samples carry no covariance.
  double odom_sigma_trans_per_m = 0.02;
  double odom_sigma_rot_per_rad = 0.02;
  double odom_sigma_rot_per_m = 0.002;
  double odom_sigma_trans_floor_m = 0.002;
  double odom_sigma_rot_floor_rad = 0.0005;
  // Bearings.
  double bearing_sigma_rad = 0.17;
  // Bearings whose RSSI is below this are refused (kRejectedLowRssi), as the
  // CSI frontend refuses such packets (DESIGN §4): far or NLOS APs give
  // poor angles. An RSSI of 0 means "unknown" and passes.
  double min_rssi_dbm = -65.0;
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale = 1.0;
  double gate_rad = 0.8;
  bool thin_bearings_per_keyframe = true;
  // APs.
  ApInitMethod ap_init = ApInitMethod::kTriangulation;
  double ap_height_m = 2.5;
  double ap_height_sigma_m = 1.0;
  double ap_dormant_after_s = 120.0;
  uint32_t max_aps = 256;
  // Per-AP constant azimuth bias estimated with this prior σ (0 = off).
  double ap_bias_sigma_rad = 0.1;
  // Array mounting: array frame -> body frame.
  Eigen::Isometry3d body_T_array = Eigen::Isometry3d::Identity();
  // Solver.
  // Solves end by max_iterations, so that the result is a function of the
  // inputs only (the daemon and `viwid run` give identical poses); the wall
  // clock budget is a safety net far above a normal solve (a budget that
  // binds makes the result load dependent).
  uint32_t max_iterations = 5;
  double max_solve_time_s = 1.0;
  uint32_t num_threads = 1;
  // PoseOutput::covariance: the newest keyframe's marginal after each solve
  // (one more Jacobian evaluation and a sparse Cholesky: ~24% more CPU per
  // keyframe update, 3.57 → 4.41 ms at the defaults, docs/estimator.md)
  // carried along the odometry since.
  // false: the covariance stays unset ("unknown").
  bool pose_covariance = true;
  // kGround: roll and pitch are the odometry's and the body does not move
  // along its own z axis (height follows slopes only); kFollowOdometry: z,
  // roll and pitch of every keyframe are the odometry's (the correction
  // map<-odom has x, y, yaw only); kGravityOnly: roll and pitch; kFree: only
  // the relative odometry factors hold them.
  VerticalModel vertical = VerticalModel::kGround;
  // Batch mode (reference only): nothing is ever marginalized.
  bool batch = false;
};

}  // namespace viwid::est
