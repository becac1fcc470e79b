#include "viwid/estimator/factors/position_prior_factor.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace viwid::est {

Eigen::Matrix3d PositionPriorFactor::SqrtInformation(const Eigen::Matrix3d& covariance) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (covariance + covariance.transpose()));
  Eigen::Vector3d inv_sqrt;
  for (int k = 0; k < 3; ++k) inv_sqrt[k] = 1.0 / std::sqrt(std::max(es.eigenvalues()[k], 1e-12));
  return es.eigenvectors() * inv_sqrt.asDiagonal() * es.eigenvectors().transpose();
}

bool PositionPriorFactor::Evaluate(double const* const* parameters, double* residuals,
                                   double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> x(parameters[0]);
  Eigen::Map<Eigen::Vector3d> r(residuals);
  r = sqrt_info_ * (x - mean_);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[0]);
    J = sqrt_info_;
  }
  return true;
}

}  // namespace viwid::est
