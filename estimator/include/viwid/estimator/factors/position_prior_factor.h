// Position prior on an AP (linear, analytic Jacobian).
//
// Residual (3): r = S · (x − μ), S a 3×3 square-root information. Uses:
//   - the AP height prior: S = diag(0, 0, 1/σ_z), μ_z = configured height —
//     azimuth does not observe height;
//   - a loose horizontal prior at initialization (σ from the initializer's
//     honest covariance, or the authors' 1 m for the reference run);
//   - a persistent-map entry (μ, Σ) when a dormant or loaded AP is seen
//     again: S = Σ^{-1/2}. Its information lives only here (see Smoother).
// Jacobian: ∂r/∂x = S.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

namespace viwid::est {

class PositionPriorFactor final : public ceres::SizedCostFunction<3, 3> {
 public:
  PositionPriorFactor(const Eigen::Vector3d& mean, const Eigen::Matrix3d& sqrt_information)
      : mean_(mean), sqrt_info_(sqrt_information) {}
  static ceres::CostFunction* Create(const Eigen::Vector3d& mean,
                                     const Eigen::Matrix3d& sqrt_information) {
    return new PositionPriorFactor(mean, sqrt_information);
  }
  // S from a covariance (symmetric eigen-decomposition; variances floored).
  static Eigen::Matrix3d SqrtInformation(const Eigen::Matrix3d& covariance);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d mean_;
  Eigen::Matrix3d sqrt_info_;
};

}  // namespace viwid::est
