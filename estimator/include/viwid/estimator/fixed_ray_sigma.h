// The σ of a fixed-pose ray (fixed_ray_factor.h) from the uncertainty of the
// pose it was frozen at.
//
// When a keyframe leaves the window, its bearings to APs not yet mature
// become rays from the pose's estimate at that moment; the pose's error then
// acts on every such ray like bearing noise. To first order, with the
// keyframe's marginal covariance Σ in the pose manifold's tangent space
// (pose.h: [δt, δφ], half-angle rotation), the predicted bearing of a target
// point x moves by J·δ with
//   J = ∂h((world_T_k ⊞ δ) · k_T_array, x) / ∂δ   (central differences),
// h the prediction the ray's factor uses: the azimuth, or for a linear
// array's (front/back-ambiguous) ray the cone angle (bearing_factor.h),
// so the pose adds J Σ Jᵀ to the ray's variance. For the azimuth a heading
// error adds its σ_yaw², a position error its component across the ray over
// the range, and their correlation enters with its sign. The constants
// (EstimatorTuning::fixed_ray_*_sigma) give σ_yaw² + (σ_pos/ρ)², the floor
// and the fallback when there is no usable marginal. The cone angle is not
// bounded by the azimuth's motion: near end-fire, for an AP above the array,
// a position error along the array axis moves it far more (and the pose's
// height, roll and pitch move it too), so each kind of ray gets its own J.
#pragma once

#include <ceres/manifold.h>

#include <Eigen/Geometry>
#include <optional>

#include "viwid/estimator/types.h"

namespace viwid::est {

// J Σ Jᵀ as above (rad²); nullopt when an input or the result is not finite,
// Σ is not symmetric positive semi-definite (within rounding), or the target
// is within 1 cm of the array horizontally (the azimuth is undefined there).
std::optional<double> FixedRayPoseVariance(const ceres::Manifold& pose_manifold,
                                           const double* world_T_k, const Matrix6d& tangent_cov,
                                           const Eigen::Isometry3d& k_T_array,
                                           const Eigen::Vector3d& target, bool ambiguous);

// The constant model: σ_yaw² + (σ_pos / ρ)².
double ConstantRayPoseVariance(double position_sigma_m, double yaw_sigma_rad, double range_m);

}  // namespace viwid::est
