// Marginalization of the window's oldest keyframe (the rules; the algebra is
// marginalization.h's, fuse's Marginalize as a free function).
//
// Every factor touching the oldest pose k0 is linearized at the current
// estimate and k0 is eliminated: the previous prior, the anchor (while k0 is
// the anchored first pose — so the gauge is carried in the prior), the
// odometry factor k0→k1, k0's vertical prior, and k0's bearings to MATURE
// APs whose whitened residual is within prior_inlier_sigmas (robust weights
// frozen). k0's bearings to immature or uninitialized APs become fixed-pose
// rays of that AP instead (fixed_ray_factor.h, fixed_ray_set.h), so an AP
// estimate that is still poor is never frozen into the prior; outliers to
// mature APs are dropped. Each bearing thus ends in exactly one place.
#pragma once

#include <ceres/loss_function.h>
#include <ceres/manifold.h>

#include <cstdint>
#include <utility>
#include <vector>

#include "viwid/estimator/measurement_model.h"
#include "viwid/estimator/options.h"
#include "viwid/estimator/problem_builder.h"
#include "viwid/estimator/tuning.h"
#include "viwid/estimator/window_policy.h"
#include "viwid/estimator/window_state.h"

namespace viwid::est {

class WindowMarginalizer {
 public:
  // All must outlive the marginalizer (the Smoother's members); the loss
  // (may be null) is the bearings' robust loss.
  WindowMarginalizer(const EstimatorOptions& options, const EstimatorTuning& tuning,
                     const MeasurementModel& model, const ceres::Manifold* pose_manifold,
                     const ceres::LossFunction* loss)
      : options_(options),
        tuning_(tuning),
        model_(model),
        pose_manifold_(pose_manifold),
        loss_(loss) {}

  // The marginal covariance of each keyframe about to leave the window (by
  // the policy) whose bearings will become fixed-pose rays
  // (tuning.fixed_ray_sigma_from_marginal), from the window problem.
  void ComputeLeavingPoseCovariances(Window* window, std::vector<ApTrack>* aps,
                                     const WindowPolicy& policy,
                                     const ProblemBuilder& builder) const;
  // Marginalizes window->keyframes[0] (at least two keyframes) into the prior
  // and removes it from the window. False when its bearings had to be left
  // out (a non-finite bearing Jacobian; the gauge and the odometry chain
  // survive) — a failure the caller counts.
  bool MarginalizeOldest(Window* window, std::vector<ApTrack>* aps);

  // Diagnostics (tuning.log_marginalized_bearings / log_marginalized_poses).
  const std::vector<MarginalizedBearing>& bearings() const { return log_; }
  const std::vector<std::pair<int64_t, Eigen::Isometry3d>>& poses() const { return poses_; }
  void ClearLogs() {
    log_.clear();
    poses_.clear();
  }

 private:
  // σ of a fixed-pose ray from keyframe kf's bearing b (fixed_ray_sigma.h).
  double FixedRaySigma(const Keyframe& kf, const RawBearing& b, const Eigen::Isometry3d& wa,
                       const ApTrack& ap) const;
  // What kf's fixed rays record as their pose's uncertainty (FixedRay::
  // pose_cov): its marginal when it was the newest keyframe, else the
  // fixed-ray constants.
  Eigen::Matrix3d FrozenPoseCovariance(const Keyframe& kf) const;

  const EstimatorOptions& options_;
  const EstimatorTuning& tuning_;
  const MeasurementModel& model_;
  const ceres::Manifold* pose_manifold_;
  const ceres::LossFunction* loss_;

  std::vector<MarginalizedBearing> log_;
  std::vector<std::pair<int64_t, Eigen::Isometry3d>> poses_;
};

}  // namespace viwid::est
