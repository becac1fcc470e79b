// Trajectory and map accuracy (`viwid eval`): absolute pose error without
// alignment, after SE(3) Umeyama alignment (what evo's APE computes with
// --align) and after SE(2) alignment in the x-y plane, relative pose error
// over a time delta, and AP position errors.
//
// Statistics use numpy's default percentile (linear interpolation between
// order statistics): for sorted values v[0..n-1], the p-th percentile is
// v[k] + f (v[k+1] - v[k]) with k + f = p/100 (n - 1).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "viwid/tool/tum.h"

namespace viwid::tool {

struct Stats {
  size_t n = 0;
  double mean = std::numeric_limits<double>::quiet_NaN();
  double rmse = std::numeric_limits<double>::quiet_NaN();
  double median = std::numeric_limits<double>::quiet_NaN();
  double p90 = std::numeric_limits<double>::quiet_NaN();
  double p99 = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
};
Stats Summarize(std::vector<double> values);
// The p-th percentile (0..100) of `sorted` (ascending, non-empty), as above.
double Percentile(const std::vector<double>& sorted, double p);

// Errors of every matched pose under one alignment.
struct PoseErrors {
  std::vector<int64_t> t_ns;
  std::vector<double> trans_m;     // |t_est - t_gt|, 3D
  std::vector<double> trans_xy_m;  // in the x-y plane
  std::vector<double> rot_deg;     // angle of R_gtᵀ R_est
};

struct AlignedResult {
  Eigen::Isometry3d alignment = Eigen::Isometry3d::Identity();  // applied to the estimate
  PoseErrors errors;
  Stats trans, trans_xy, rot_deg;
};

struct EvalOptions {
  // Ground truth is interpolated (linear / slerp) at each estimate time when
  // the two bracketing ground-truth poses are at most this far apart; an
  // estimate time outside the ground truth, or in a larger gap, is skipped.
  double max_gap_s = 0.5;
  double rpe_delta_s = 1.0;  // relative pose error between poses this far apart
};

struct TrajectoryResult {
  size_t estimate_poses = 0;
  size_t matched = 0;
  double duration_s = 0.0;         // of the matched part
  double gt_length_m = 0.0;        // ground-truth path length over the matched part
  AlignedResult unaligned;         // frames taken to coincide (as the estimator's do at start)
  AlignedResult se3;               // rigid 3D Umeyama, no scale
  AlignedResult se2;               // rotation about z + x-y translation
  Stats rpe_trans_m, rpe_rot_deg;  // relative pose error over rpe_delta_s
  double rpe_delta_s = 0.0;
};

// Evaluates `estimate` against `groundtruth` (both sorted by time). Throws
// InputError when fewer than 3 poses can be matched.
TrajectoryResult EvaluateTrajectory(const Trajectory& groundtruth, const Trajectory& estimate,
                                    const EvalOptions& options = {});

// Ground truth at t_ns by interpolation; false outside or in a gap > max_gap_s.
bool InterpolatePose(const Trajectory& trajectory, int64_t t_ns, double max_gap_s,
                     Eigen::Isometry3d* pose);

struct ApPosition {
  std::string id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

struct ApError {
  std::string id;
  bool estimated = false;  // the estimate has this AP
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();
  double error_m = 0.0, error_xy_m = 0.0;          // unaligned
  double error_se3_m = 0.0, error_se3_xy_m = 0.0;  // after the trajectory's SE(3) alignment
};
struct ApResult {
  std::vector<ApError> aps;    // one per true AP, in the truth file's order
  size_t extra_estimated = 0;  // estimated APs absent from the truth
  Stats error_m, error_xy_m, error_se3_m;
};
// Matches APs by id. The SE(3) column applies `se3_alignment` (the
// trajectory's) to the estimated positions.
ApResult EvaluateAps(const std::vector<ApPosition>& truth, const std::vector<ApPosition>& estimate,
                     const Eigen::Isometry3d& se3_alignment);

}  // namespace viwid::tool
