// The information of an AP's fixed rays with their shared pose error
// (fixed_ray_information.h).
#include "viwid/estimator/fixed_ray_information.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>

#include "viwid/estimator/factors/fixed_ray_factor.h"
#include "viwid/estimator/measurement_model.h"

namespace viwid::est {

Eigen::MatrixXd SharedPoseErrorInformation(const std::vector<RayRow>& rows,
                                           const Eigen::Vector2d& ap_xy,
                                           const Eigen::Matrix3d& shared_cov) {
  if (rows.empty()) return Eigen::MatrixXd();
  const int d = static_cast<int>(rows.front().jacobian.size());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(d, d);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(d, 3);
  for (const RayRow& row : rows) {
    const Eigen::RowVectorXd& j = row.jacobian;
    const Eigen::Vector2d v = ap_xy - row.origin;
    // The shared error acts as the AP moved by −(δt + δψ ẑ×v).
    const Eigen::RowVector3d g(-j(0), -j(1), -(j(0) * -v.y() + j(1) * v.x()));
    H.noalias() += j.transpose() * j;
    B.noalias() += j.transpose() * g;
  }
  // The solve fits the AP as if the rays were independent, so its error
  // covariance is the sandwich H⁺ (H + B Σ_e Bᵀ) H⁺ over the directions the
  // rays observe (H = V Λ Vᵀ); the information returned is its inverse there:
  //   V Λ (Λ + Vᵀ B Σ_e Bᵀ V)⁻¹ Λ Vᵀ.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (H + H.transpose()));
  const double floor = 1e-12 * std::max(es.eigenvalues().cwiseAbs().maxCoeff(), 1e-300);
  int observed = 0;
  for (int i = 0; i < d; ++i) observed += es.eigenvalues()(i) > floor ? 1 : 0;
  if (observed == 0) return Eigen::MatrixXd::Zero(d, d);
  const Eigen::MatrixXd V = es.eigenvectors().rightCols(observed);
  const Eigen::VectorXd lambda = es.eigenvalues().tail(observed);
  const Eigen::MatrixXd VB = V.transpose() * B;
  const Eigen::MatrixXd inner =
      Eigen::MatrixXd(lambda.asDiagonal()) + VB * shared_cov * VB.transpose();
  const Eigen::MatrixXd core =
      lambda.asDiagonal() * inner.ldlt().solve(Eigen::MatrixXd(lambda.asDiagonal()));
  Eigen::MatrixXd out = V * core * V.transpose();
  return 0.5 * (out + out.transpose());
}

std::optional<MarginalPrior> FixedRayCovariancePrior(const ApTrack& ap, bool with_bias,
                                                     const ceres::LossFunction* loss,
                                                     const std::vector<size_t>& rays,
                                                     const FixedRayEvaluator& evaluate) {
  const int d = with_bias ? 4 : 3;
  std::vector<RayRow> rows;
  rows.reserve(rays.size());
  Eigen::Matrix3d shared = Eigen::Matrix3d::Zero();
  for (size_t i : rays) {
    const FixedRay& ray = ap.fixed_rays.at(i);
    double r = 0.0;
    double j_ap[3];
    double j_bias = 0.0;
    if (!evaluate(i, &r, j_ap, &j_bias) || !std::isfinite(r)) return std::nullopt;
    const double w = RobustWeight(loss, r * r);  // the weight the solve gives it
    RayRow row;
    row.jacobian.resize(d);
    row.jacobian << w * j_ap[0], w * j_ap[1], w * j_ap[2];
    if (with_bias) row.jacobian(3) = w * j_bias;
    if (!row.jacobian.allFinite()) return std::nullopt;
    row.origin = ray.world_T_array.translation().head<2>();
    rows.push_back(std::move(row));
    shared += ray.pose_cov;
  }
  if (rows.empty()) return std::nullopt;
  shared /= static_cast<double>(rows.size());
  const Eigen::MatrixXd H =
      SharedPoseErrorInformation(rows, Eigen::Vector2d(ap.x[0], ap.x[1]), shared);

  MarginalPrior prior;
  prior.keys.push_back({BlockKind::kAp, ap.index});
  prior.types.push_back(BlockType::kEuclidean);
  prior.ambient.push_back(3);
  prior.linearization_point.push_back({ap.x[0], ap.x[1], ap.x[2]});
  if (with_bias) {
    prior.keys.push_back({BlockKind::kBias, ap.index});
    prior.types.push_back(BlockType::kEuclidean);
    prior.ambient.push_back(1);
    prior.linearization_point.push_back({ap.bias});
  }
  int dropped = 0;
  InformationSquareRoot(H, Eigen::VectorXd::Zero(d), MarginalizationOptions(), &prior.A, &prior.r0,
                        &dropped);
  if (prior.A.rows() == 0) return std::nullopt;
  return prior;
}

std::optional<MarginalPrior> FixedRayCovariancePrior(const ApTrack& ap, bool with_bias,
                                                     const ceres::LossFunction* loss) {
  std::vector<size_t> rays;
  for (size_t i = 0; i < ap.fixed_rays.size(); ++i) {
    if (!MeasurementModel::TooCloseForABearing(ap, ap.fixed_rays[i].world_T_array)) {
      rays.push_back(i);
    }
  }
  double bias = ap.bias;
  const double* params[2] = {ap.x.data(), &bias};
  return FixedRayCovariancePrior(
      ap, with_bias, loss, rays, [&](size_t i, double* r, double* j_ap, double* j_bias) {
        const FixedRay& ray = ap.fixed_rays[i];
        const std::unique_ptr<ceres::CostFunction> cost(
            with_bias ? FixedRayFactor::CreateWithBias(ray) : FixedRayFactor::Create(ray));
        double* jacobians[2] = {j_ap, j_bias};
        return cost->Evaluate(params, r, jacobians);
      });
}

}  // namespace viwid::est
