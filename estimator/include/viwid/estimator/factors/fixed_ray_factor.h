// Fixed-pose ray: a bearing on the AP alone, from an array pose that is no
// longer a parameter (its keyframe has left the window).
//
// Used for (a) bearings recorded before the AP was initialized whose
// keyframes were already marginalized, and (b) bearings of a keyframe being
// marginalized to an AP that is still immature (its estimate poor), so that
// the poor estimate is not frozen into the marginalization prior. The pose is
// its last estimate, world_T_array; the pose's own uncertainty is folded into
// the noise: σ_eff² = σ² + (σ_pos / ρ)² + σ_yaw², ρ the horizontal range at
// creation (see Smoother), or optionally the pose's marginal covariance
// propagated to the azimuth (fixed_ray_sigma.h). A bearing becomes either a
// fixed ray or part of the prior, never both, so its information is counted
// once.
//
// Residual (1): r = AzimuthResidual(h(world_T_array, x), z − b, ambiguous) / σ_eff,
// with h and the max-mixture as in bearing_model.h.
#pragma once

#include <cstdint>

#include <ceres/cost_function.h>

#include <Eigen/Geometry>

namespace viwid::est {

struct FixedRay {
  int64_t t_ns = 0;
  Eigen::Isometry3d world_T_array = Eigen::Isometry3d::Identity();
  double azimuth_rad = 0.0;
  double sigma_rad = 0.07;  // σ_eff, pose uncertainty included
  bool ambiguous = false;
  // Covariance of the frozen pose over (x, y, yaw) in the world frame when
  // the ray was made (fixed_ray_information.h: the rays' shared error).
  Eigen::Matrix3d pose_cov = Eigen::Matrix3d::Zero();
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

class FixedRayFactor {
 public:
  // Parameter blocks: ap (3).
  static ceres::CostFunction* Create(const FixedRay& ray);
  // Parameter blocks: ap (3), bias (1).
  static ceres::CostFunction* CreateWithBias(const FixedRay& ray);
};

}  // namespace viwid::est
