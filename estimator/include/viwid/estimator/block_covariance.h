// The marginal covariance of ONE parameter block of a Ceres problem, cheaply.
//
// What ceres::Covariance gives for that block, computed from the Jacobian J
// at the current parameter values (Problem::Evaluate: tangent space, robust
// losses applied, as ceres::Covariance does) by a sparse Cholesky of
// H = JᵀJ in the caller's elimination order with the block LAST: with
// H = L·Lᵀ, L = [L₁₁ 0; L₂₁ L₂₂], the Schur complement of the other blocks is
// H₂₂ − H₂₁H₁₁⁻¹H₁₂ = L₂₂L₂₂ᵀ, and the block's marginal covariance is its
// inverse. For the smoother's window (a chain of poses) the order "poses
// oldest first, then the APs, the newest pose last" fills little:
// eliminating pose k only links pose k+1 with the APs pose k saw.
// Measured on the latency bench (20 s window, 8 APs, CPU per keyframe
// update): +0.84 ms over no covariance (3.57 → 4.41 ms, ~24%), against +1.5 ms
// (→ 5.06 ms) for ceres::Covariance (SPARSE_QR) on the same live problem,
// whose QR, ordering and sparsity bookkeeping dominate. Of ours, the
// Jacobian evaluation is about half, JᵀJ and the Cholesky the rest.
#pragma once

#include <ceres/problem.h>

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace viwid::est {

// Tangent-space covariance of the last block of `order` (tangent size²).
// `order` lists every parameter block of the problem that is not held
// constant, each once, in elimination order (the order only changes the
// cost). nullopt when `order` does not match the problem, the evaluation
// fails or is not finite, or H is numerically rank deficient / not positive
// definite (a Cholesky pivot L_ii² ≤ 1e-12 × H_ii: direction i is not
// observed beyond what the others explain; scale-invariant per block).
// Only evaluates the problem; nothing is modified. `residual_blocks`
// (optional): evaluate only these (default: all of the problem's).
std::optional<Eigen::MatrixXd> LastBlockMarginalCovariance(
    ceres::Problem* problem, const std::vector<double*>& order,
    const std::vector<ceres::ResidualBlockId>* residual_blocks = nullptr);

// The order for a chain of poses (oldest first, non-empty): the poses but
// the newest, every other variable block of the problem (in the problem's
// order), the newest pose last. Taken from the problem, not from the
// caller's idea of what it holds: a block the caller forgot (e.g. one a
// marginal prior still references) would otherwise make every order refused.
// Poses not in the problem or held constant are left out; empty when the
// newest one is.
std::vector<double*> PoseChainOrder(ceres::Problem* problem, const std::vector<double*>& poses);

}  // namespace viwid::est
