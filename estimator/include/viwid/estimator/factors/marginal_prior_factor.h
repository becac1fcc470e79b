// The marginalization prior as a cost function (see marginalization.h).
//
// Residual (rank of the prior): r = r₀ + Σ_i A_i · Minus(x_i, x̄_i), where A_i
// are the prior's columns of block i and Minus is the tangent difference on
// the block's manifold: x − x̄ for R^n, [t − t̄ ; QuaternionMinus(q, q̄)] for a
// pose — the quaternion sign canonicalized, so q and −q give the same
// residual (Ceres' EigenQuaternionManifold::Minus would not).
// Jacobians (ambient): ∂r/∂x_i = A_i for R^n; for a pose [A_t | A_φ · D]
// with D = ∂QuaternionMinus(q, q̄)/∂q (3×4) by forward-mode autodiff.
#pragma once

#include <ceres/cost_function.h>

#include "viwid/estimator/marginalization.h"

namespace viwid::est {

class MarginalPriorFactor final : public ceres::CostFunction {
 public:
  explicit MarginalPriorFactor(MarginalPrior prior);
  // Null when the prior is empty or has no information (rank 0).
  static ceres::CostFunction* Create(const MarginalPrior& prior);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const MarginalPrior& prior() const { return prior_; }

 private:
  MarginalPrior prior_;
  std::vector<int> offsets_;
};

}  // namespace viwid::est
