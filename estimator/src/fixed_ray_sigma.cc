// The σ of a fixed-pose ray from its pose's marginal (fixed_ray_sigma.h).
#include "viwid/estimator/fixed_ray_sigma.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "viwid/estimator/factors/bearing_factor.h"
#include "viwid/estimator/pose.h"

namespace viwid::est {

std::optional<double> FixedRayPoseVariance(const ceres::Manifold& pose_manifold,
                                           const double* world_T_k, const Matrix6d& tangent_cov,
                                           const Eigen::Isometry3d& k_T_array,
                                           const Eigen::Vector3d& target, bool ambiguous) {
  if (!tangent_cov.allFinite() || !k_T_array.matrix().allFinite() || !target.allFinite()) {
    return std::nullopt;
  }
  for (int i = 0; i < 7; ++i) {
    if (!std::isfinite(world_T_k[i])) return std::nullopt;
  }
  const double scale = std::max(tangent_cov.diagonal().cwiseAbs().maxCoeff(), 1e-300);
  if ((tangent_cov - tangent_cov.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale ||
      Eigen::SelfAdjointEigenSolver<Matrix6d>(tangent_cov, Eigen::EigenvaluesOnly)
              .eigenvalues()
              .minCoeff() < -1e-9 * scale) {
    return std::nullopt;
  }
  const Eigen::Isometry3d wa = ToIsometry(world_T_k) * k_T_array;
  if ((target - wa.translation()).head<2>().norm() < 0.01) return std::nullopt;

  // Central differences on the manifold; the step is far below any pose σ
  // that matters and far above rounding of an azimuth.
  const double step = 1e-6;
  Eigen::Matrix<double, 1, 6> J;
  for (int i = 0; i < 6; ++i) {
    double delta[6] = {0, 0, 0, 0, 0, 0};
    double plus[7];
    double minus[7];
    delta[i] = step;
    if (!pose_manifold.Plus(world_T_k, delta, plus)) return std::nullopt;
    delta[i] = -step;
    if (!pose_manifold.Plus(world_T_k, delta, minus)) return std::nullopt;
    const double hp = PredictBearing(ToIsometry(plus) * k_T_array, target, ambiguous);
    const double hm = PredictBearing(ToIsometry(minus) * k_T_array, target, ambiguous);
    J(i) = WrapAngle(hp - hm) / (2.0 * step);
  }
  const double var = (J * tangent_cov * J.transpose())(0, 0);
  if (!std::isfinite(var)) return std::nullopt;
  return std::max(var, 0.0);
}

double ConstantRayPoseVariance(double position_sigma_m, double yaw_sigma_rad, double range_m) {
  return yaw_sigma_rad * yaw_sigma_rad + std::pow(position_sigma_m / range_m, 2);
}

}  // namespace viwid::est
