// What an AP's fixed-pose rays know about it once their frozen poses' error
// is counted as what it is: one error shared by all of them.
//
// A fixed ray (factors/fixed_ray_factor.h) is a bearing whose pose left the
// window before the AP was mature; the pose is frozen at its estimate then.
// The solve treats the rays as independent, each with the pose's uncertainty
// folded into its σ (fixed_ray_sigma.h). That is right for the position of
// the minimum but not for how well the rays know the AP: the poses an AP was
// mapped from are off by nearly the same amount (the trajectory's error at
// that time), so 48 rays know the AP no better than that error, however
// many there are. Counted as independent, the AP's covariance shrinks like
// 1/N, and the published pose, which the APs hold, inherits that
// (measured: AP map NEES 6–43 on the validation runs).
//
// Model: ray i's whitened residual is r_i + J_i δ + G_i e, with δ the AP (and
// bias) tangent, J_i its robust-weighted Jacobian, and e = (δx, δy, δψ) an
// error of the frozen poses common to all rays, e ~ N(0, Σ_e) in the world
// frame. Moving a ray's pose by δt and turning it by δψ about its own origin
// changes its residual as moving the AP by −(δt + δψ ẑ×(x_ap − o_i)) does, so
//   G_i = −J_i,xy · [I₂ | ẑ×(x_ap − o_i)_xy]    (the AP's x, y columns).
// The solve fits the AP by least squares as if the rays were independent,
// so the AP it returns scatters by the sandwich
//   Cov = H⁺ (H + B Σ_e Bᵀ) H⁺,   H = JᵀJ, B = JᵀG,
// over the directions the rays observe; its inverse there is what this file
// gives. It is H for Σ_e = 0; for a shared translation alone (G = −J·[I₂;0])
// it is (H⁻¹ + Σ_t)⁻¹: never more certain than the poses the rays came from.
// With the AP's bias in the state, a shared heading error is a bias shift
// (G's heading column is the bias column), and this is also the information
// of the best (correlated) fit; without it, the independent fit scatters
// more than the best one would, and this says by how much.
#pragma once

#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "viwid/estimator/marginalization.h"
#include "viwid/estimator/window_state.h"

namespace viwid::est {

// One ray as the formula above needs it: its whitened, robust-weighted
// Jacobian row over the AP's tangent (3, then the bias's 1 when it has one)
// and its origin's horizontal position.
struct RayRow {
  Eigen::RowVectorXd jacobian;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
};

// The information above for rows of equal length d (the AP's 3 [+ bias 1]); `ap_xy` the
// AP's horizontal estimate, `shared_cov` Σ_e over (x, y, yaw) in the world
// frame (symmetric positive semi-definite). d × d, symmetric.
Eigen::MatrixXd SharedPoseErrorInformation(const std::vector<RayRow>& rows,
                                           const Eigen::Vector2d& ap_xy,
                                           const Eigen::Matrix3d& shared_cov);

// Evaluates the AP's fixed ray `ray` (an index into ApTrack::fixed_rays) at
// the current estimate: its whitened residual, without the loss, and its
// Jacobians over the AP (3) and the bias (1; not written without one). False
// when it cannot be evaluated.
using FixedRayEvaluator =
    std::function<bool(size_t ray, double* residual, double* jacobian_ap, double* jacobian_bias)>;

// The AP's fixed rays `rays` (indices into ApTrack::fixed_rays, evaluated by
// `evaluate`) as one linear factor over [AP, bias (when `with_bias`)]
// carrying that information, at the current estimate, with r₀ = 0: it says
// how well the rays know the AP, not where it is, so it stands in for them in
// a covariance, never in a solve. Each ray is weighted as the solve weighs it
// under `loss` (may be null). Σ_e is the mean of the rays' own pose
// covariances (FixedRay::pose_cov), so an AP mapped while the trajectory was
// uncertain stays uncertain. nullopt when there are no rays or one cannot be
// evaluated.
std::optional<MarginalPrior> FixedRayCovariancePrior(const ApTrack& ap, bool with_bias,
                                                     const ceres::LossFunction* loss,
                                                     const std::vector<size_t>& rays,
                                                     const FixedRayEvaluator& evaluate);

// The same for the rays a window problem would use (not from under the AP),
// each evaluated by a factor of its own: for a caller without the problem.
std::optional<MarginalPrior> FixedRayCovariancePrior(const ApTrack& ap, bool with_bias,
                                                     const ceres::LossFunction* loss);

}  // namespace viwid::est
