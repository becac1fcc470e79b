// Scores of one run for viwid_bench_validation: the online (published)
// trajectory against the ground truth without alignment, the pose's other
// degrees of freedom (tilt, height, yaw), the SE(2)-aligned error, the
// published covariance's consistency, and the AP map.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "viwid/tool/eval.h"
#include "viwid/tool/tum.h"

namespace viwid::est::bench {

struct RunScore {
  double xy_median = 0, xy_p90 = 0, xy_max = 0;  // unaligned XY error, m
  double se2_median = 0, se2_p90 = 0;            // after SE(2) alignment, m
  double yaw_median_deg = 0;                     // |yaw error|, unaligned
  double tilt_p90_deg = 0;                       // angle between the body z axes
  double z_p90_m = 0;                            // |z error|
  // Per matched estimate pose: time and XY error (recovery comparisons).
  std::vector<int64_t> t_ns;
  std::vector<double> xy_err;
};

RunScore ScoreTrajectory(const tool::Trajectory& groundtruth, const tool::Trajectory& estimate);

// One published pose and its covariance: 6x6, (x, y, z, rot_x, rot_y,
// rot_z), a body-frame perturbation (viwid.v1.PoseEstimate.covariance).
struct PublishedPose {
  int64_t t_ns = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

// Is the published covariance as large as the error? NEES per pose matched
// to the truth: XY eᵀΣ⁻¹e with Σ the position block rotated to the world
// frame (χ² with 2 degrees of freedom when consistent: median 1.39, 95%
// below 5.99), yaw (e_yaw / σ_rot_z)² (χ²₁: median 0.45, 95% below 3.84).
// A median far above those is an overconfident covariance: a filter that
// fuses the pose would trust it too much.
struct ConsistencyScore {
  size_t samples = 0;  // poses with a covariance, matched to the truth
  size_t without = 0;  // published poses without one (unknown)
  double xy_nees_median = 0;
  double xy_within_95 = 0;  // share of XY NEES ≤ 5.99
  double yaw_nees_median = 0;
  double xy_sigma_median = 0;  // median √(largest eigenvalue of Σ_xy), m
};
ConsistencyScore ScoreConsistency(const tool::Trajectory& groundtruth,
                                  const std::vector<PublishedPose>& poses, size_t without);

struct MapScore {
  int found = 0;        // true APs with an estimate
  double xy_median = 0;  // m
  double xy_max = 0;
  double z_max = 0;  // |height error| at most, m
  // Over the found APs with a covariance: XY NEES (as ConsistencyScore's);
  // 0 when none has one.
  double xy_nees_median = 0;
};
// covariances: 3x3 (x, y, z) by AP id, for the estimates that have one.
MapScore ScoreMap(const std::vector<tool::ApPosition>& truth,
                  const std::vector<tool::ApPosition>& estimate,
                  const std::map<std::string, Eigen::Matrix3d>& covariances = {});

}  // namespace viwid::est::bench
