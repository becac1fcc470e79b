// Odometry between-factor of two keyframe poses (DESIGN §5).
//
// Measurement: the relative pose i_T_j = (Δt, Δq) composed from the odometry
// samples between the keyframes, with covariance Σ in the convention below.
// Residual (6):
//   e_t = R_iᵀ (t_j − t_i) − Δt                 (translation error, frame i)
//   e_φ = 2 · vec(Δq⁻¹ ⊗ q_i⁻¹ ⊗ q_j)            (rotation error, frame j)
//   r   = S · [e_t; e_φ],  S = Σ^{-1/2} (square-root information, SᵀS = Σ⁻¹)
// The relative quaternion's sign is canonicalized (w ≥ 0) so the residual is
// the small rotation, not its 2π twin. e_φ is the right-perturbation error
// q_ij,est = Δq ⊗ Exp(e_φ) to first order, matching how OdometryBuffer
// composes Σ. Model: Ceres examples/slam/pose_graph_3d.
#pragma once

#include <ceres/cost_function.h>

#include "viwid/estimator/types.h"

namespace viwid::est {

class OdometryFactor {
 public:
  // i_T_j: measured relative pose; sqrt_information: S above (6×6).
  static ceres::CostFunction* Create(const Eigen::Isometry3d& i_T_j,
                                     const Matrix6d& sqrt_information);
};

// S = Σ^{-1/2} via the eigen-decomposition (Σ symmetric positive definite;
// eigenvalues floored at min_variance). Returns a symmetric S.
Matrix6d SqrtInformation(const Matrix6d& covariance, double min_variance = 1e-12);

}  // namespace viwid::est
