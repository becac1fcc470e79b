// Marginalization as a pure function (fuse-style): linearize a set of factors
// at the current values, eliminate some blocks, return a prior on the rest.
//
// Given factors f_k(x) with robust losses ρ_k, the Gauss-Newton model at x̄ is
//   Σ_k ‖w_k (r_k + J_k δ)‖²,  w_k = sqrt(ρ_k'(‖r_k‖²))   (robust weights frozen),
// with J_k the Jacobian in tangent coordinates (ambient Jacobian × the
// manifold's PlusJacobian) and δ = Minus(x, x̄). Stacked as H = Σ JᵀJ,
// b = Σ Jᵀr over [marginalized m | kept k], the Schur complement
//   H* = H_kk − H_km H_mm⁺ H_mk,   b* = b_k − H_km H_mm⁺ b_m
// is the information on the kept blocks (H_mm⁺ a rank-safe pseudo-inverse).
// A square root is taken by the eigen-decomposition H* = V Λ Vᵀ, keeping the
// eigenvalues above a threshold (dropped directions carry no information):
//   A = Λ^{1/2} Vᵀ,  r₀ = Λ^{-1/2} Vᵀ b*,
// so that ‖r₀ + A δ‖² = δᵀH*δ + 2 δᵀb* + const — the same quadratic. The prior
// residual is r = r₀ + A · Minus(x, x̄) (MarginalPriorFactor), linearization
// point x̄ fixed at the values given here. Its size is the number of kept
// tangent dimensions, independent of how many blocks were ever eliminated.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

namespace viwid::est {

enum class BlockType : uint8_t { kEuclidean, kPose };
enum class BlockKind : uint8_t { kPose, kAp, kBias, kOther };

// Identifies a parameter block independently of its memory address.
struct BlockKey {
  BlockKind kind = BlockKind::kOther;
  int64_t id = 0;
  bool operator<(const BlockKey& o) const {
    return kind != o.kind ? kind < o.kind : id < o.id;
  }
  bool operator==(const BlockKey& o) const { return kind == o.kind && id == o.id; }
  bool operator!=(const BlockKey& o) const { return !(*this == o); }
};

// A parameter block as the marginalization sees it: where its current value
// lives and its manifold. `linearization` (optional): the point at which the
// Jacobians are evaluated instead of the current value (first-estimate
// Jacobians); the residual is still the current one, carried to that point
// (r(x̂) − J·Minus(x̂, x̄)), and the prior's x̄ for the block is that point.
// A block takes the first non-null linearization among the factors' refs.
struct BlockRef {
  BlockKey key;
  BlockType type = BlockType::kEuclidean;
  int ambient = 0;                        // 7 for a pose, n for R^n
  double* values = nullptr;               // not owned; read only
  const double* linearization = nullptr;  // not owned; null: at `values`
  int tangent() const { return type == BlockType::kPose ? 6 : ambient; }
};

struct LinearizedFactor {
  const ceres::CostFunction* cost = nullptr;  // not owned
  const ceres::LossFunction* loss = nullptr;  // not owned, may be null
  std::vector<BlockRef> blocks;               // in the cost function's order
};

// A linear prior over blocks: r = r₀ + A · [Minus(x_i, x̄_i)]_i.
struct MarginalPrior {
  std::vector<BlockKey> keys;
  std::vector<BlockType> types;
  std::vector<int> ambient;
  std::vector<std::vector<double>> linearization_point;
  Eigen::MatrixXd A;   // rank × tangent_dim
  Eigen::VectorXd r0;  // rank

  bool empty() const { return keys.empty(); }
  int tangent_dim() const;
  int TangentOffset(size_t i) const;
  int Find(const BlockKey& key) const;  // index into keys or −1
  // Information H = AᵀA and gradient term b = Aᵀr₀ at the linearization point.
  Eigen::MatrixXd Information() const { return A.transpose() * A; }
};

struct MarginalizationOptions {
  // Eigenvalues of H* at or below max(absolute, relative·λ_max) are dropped.
  double eigenvalue_threshold_absolute = 1e-9;
  double eigenvalue_threshold_relative = 1e-13;
};

struct MarginalizationResult {
  MarginalPrior prior;
  std::vector<double> factor_weights;  // w_k per input factor (1 without loss)
  int dropped_dimensions = 0;          // kept tangent dims without information
  bool ok = false;                     // false: a factor failed or produced non-finite values
};

// Marginalizes the blocks in `marginalize` out of the factors' joint
// linearization. Blocks of the factors not in `marginalize` are kept (sorted
// by key). Factors are not modified or owned.
MarginalizationResult Marginalize(const std::vector<LinearizedFactor>& factors,
                                  const std::vector<BlockKey>& marginalize,
                                  const MarginalizationOptions& options = {});

// The weight a robust loss gives a residual of squared norm `squared_norm`
// in a linearization: √ρ'(s) (1 without a loss), the same for every factor
// the estimator linearizes.
double RobustWeight(const ceres::LossFunction* loss, double squared_norm);

// Square root of an information matrix as above (rows: kept eigen-directions).
void InformationSquareRoot(const Eigen::MatrixXd& H, const Eigen::VectorXd& b,
                           const MarginalizationOptions& options, Eigen::MatrixXd* A,
                           Eigen::VectorXd* r0, int* dropped);

// Covariance of the tangent block [offset, offset+size) from an information
// matrix (pseudo-inverse over the directions with information).
Eigen::MatrixXd MarginalCovariance(const Eigen::MatrixXd& H, int offset, int size);

}  // namespace viwid::est
