// The published pose's covariance (PoseOutput::covariance): conversions from
// the smoother's internal conventions to the published one, and the
// propagation from the reference keyframe to the output instant.
//
// Published convention (types.h, estimates.proto): body-frame perturbation
//   T' = T · Exp(ξ),  ξ = [ρ; θ],  ρ (m) and θ (rad, full-angle rotation
//   vector) both in the body frame, order (x, y, z, rot_x, rot_y, rot_z).
// To first order T · Exp(ξ) = (R · Exp(θ), t + R·ρ) (the SE(3) exponential's
// V(θ) = I + O(θ) only matters at second order).
//
// 1. Keyframe pose block (pose.h) on Ceres 2.1's manifold, tangent
//    δ = [δt; δφ]: t' = t + δt (world frame) and q' = Exp_h(δφ) ⊗ q with
//    Exp_h(δφ) = [cos|δφ|, sin|δφ| δφ/|δφ|] (ceres/manifold.h), a rotation by
//    2|δφ| about δφ/|δφ| applied on the LEFT: R' = Exp(2δφ)·R.
//    Since Exp(a)·R = R·Exp(Rᵀa):  θ = 2·Rᵀ·δφ,  and R·ρ = δt:  ρ = Rᵀ·δt.
//      ξ = J·δ,  J = [Rᵀ, 0; 0, 2Rᵀ],  Σ_body = J Σ_tangent Jᵀ.
// 2. Odometry increment Δ = (R_Δ, t_Δ) (odometry_buffer.h): t' = t_Δ + δt with
//    δt in the increment's start frame, R' = R_Δ·Exp(δφ):
//      ρ = R_Δᵀ·δt, θ = δφ:  J_Δ = [R_Δᵀ, 0; 0, I].
// 3. Published pose T = T_k · Δ (newest solved keyframe k composed with the
//    odometry since it). With T_k' = T_k·Exp(ξ_k), Δ' = Δ·Exp(ξ_Δ):
//      T' = T_k·Δ · Exp(Ad(Δ⁻¹)·ξ_k) · Exp(ξ_Δ) ≈ T · Exp(Ad(Δ⁻¹)·ξ_k + ξ_Δ),
//      Ad(Δ⁻¹) = [R_Δᵀ, −R_Δᵀ[t_Δ]×; 0, R_Δᵀ].
//    The odometry since k is in no factor yet, so it is independent of the
//    keyframe's estimate: Σ = Ad Σ_k Adᵀ + J_Δ Σ_Δ J_Δᵀ.
#pragma once

#include <optional>

#include "viwid/estimator/odometry_buffer.h"
#include "viwid/estimator/types.h"

namespace viwid::est {

// J of (1) at the pose block [tx ty tz qx qy qz qw].
Matrix6d TangentToBodyJacobian(const double* pose);
// J_Δ of (2).
Matrix6d IncrementToBodyJacobian(const Eigen::Isometry3d& i_T_j);
// Ad(k_T_t⁻¹) of (3): carries a body-frame perturbation of k to one of k·k_T_t.
Matrix6d BodyPerturbationTransport(const Eigen::Isometry3d& k_T_t);

// Σ of (3) from the keyframe's body-frame covariance and the odometry since
// it; nullopt unless the result is finite and positive definite.
std::optional<Matrix6d> PublishedPoseCovariance(const Matrix6d& keyframe_body_cov,
                                                const RelativeMotion& since_keyframe);

// The world-frame covariance of the horizontal position (x, y) of a pose
// map_T_body published with body_cov: the position part is in the body
// frame (ρ = Rᵀδt), so Σ_world = R Σ_ρρ Rᵀ, of which the top-left 2×2.
// What a consumer compares with a world-frame position error (NEES).
Eigen::Matrix2d WorldXyCovariance(const Eigen::Isometry3d& map_T_body, const Matrix6d& body_cov);

// The world-frame covariance over (x, y, yaw) of a pose block from its
// tangent covariance (1): δt is already world-frame and the world yaw is
// 2·δφ_z, so rows (0, 1, 5) with the last doubled.
Eigen::Matrix3d TangentToWorldXyYawCovariance(const Matrix6d& tangent_cov);

// Symmetrized m when it is finite and positive definite, else nullopt.
std::optional<Matrix6d> UsableCovariance(const Matrix6d& m);

}  // namespace viwid::est
