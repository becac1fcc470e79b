// An AP's fixed rays know it no better than the poses they were frozen at
// (fixed_ray_information.h): their information with the shared pose error.
#include "viwid/estimator/fixed_ray_information.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <memory>
#include <random>

#include "fixtures.h"
#include "viwid/estimator/factors/fixed_ray_factor.h"

namespace viwid::est {
namespace {

using testing::Planar;

std::vector<RayRow> RandomRows(int n, int d, std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<RayRow> rows(n);
  for (RayRow& row : rows) {
    row.jacobian.resize(d);
    for (int i = 0; i < d; ++i) row.jacobian(i) = g(*rng);
    row.origin = Eigen::Vector2d(3.0 * g(*rng), 3.0 * g(*rng));
  }
  return rows;
}

TEST(FixedRayInformation, WithoutASharedErrorItIsTheRaysOwnInformation) {
  std::mt19937 rng(1);
  const std::vector<RayRow> rows = RandomRows(12, 4, &rng);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(4, 4);
  for (const RayRow& r : rows) H += r.jacobian.transpose() * r.jacobian;
  const Eigen::MatrixXd out =
      SharedPoseErrorInformation(rows, Eigen::Vector2d(1.0, 2.0), Eigen::Matrix3d::Zero());
  EXPECT_LT((out - H).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(FixedRayInformation, ASharedTranslationAddsItsCovarianceToTheAps) {
  // Azimuth rays see the AP's x and y only (third column zero): with a
  // shared translation error alone, the AP's xy covariance is the rays'
  // own plus the translation's, exactly.
  std::mt19937 rng(2);
  std::vector<RayRow> rows = RandomRows(30, 3, &rng);
  for (RayRow& r : rows) r.jacobian(2) = 0.0;
  Eigen::Matrix3d shared = Eigen::Matrix3d::Zero();
  shared.topLeftCorner<2, 2>() << 0.09, 0.02, 0.02, 0.04;
  const Eigen::MatrixXd out = SharedPoseErrorInformation(rows, Eigen::Vector2d(0.5, -1.0), shared);
  Eigen::Matrix2d H = Eigen::Matrix2d::Zero();
  for (const RayRow& r : rows) H += r.jacobian.head<2>().transpose() * r.jacobian.head<2>();
  const Eigen::Matrix2d expected = (H.inverse() + shared.topLeftCorner<2, 2>()).inverse();
  EXPECT_LT((out.topLeftCorner<2, 2>() - expected).cwiseAbs().maxCoeff(), 1e-9 * H.norm());
  EXPECT_LT(out.col(2).cwiseAbs().maxCoeff(), 1e-12);
}

// Monte Carlo with the real factor: 40 rays from poses along a path, all
// frozen with one common error (position and heading) plus independent
// bearing noise; the AP fitted from them scatters as the prior's
// covariance says, and far more than the rays counted as independent say.
TEST(FixedRayInformation, MatchesTheScatterOfApsMappedFromPosesWithACommonError) {
  const Eigen::Vector3d ap_true(0.5, 1.5, 2.5);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 40; ++i) {
    const double s = -4.0 + 8.0 * i / 39.0;
    poses.push_back(Planar(s, -3.0 + 0.2 * s, 0.3 * s));
  }
  const double sigma = 0.05;
  // The heading's share dominates (0.06 rad at 3–5 m: 0.2–0.3 m), so that a
  // wrong lever arm fails the test.
  Eigen::Matrix3d shared = Eigen::Vector3d(0.1 * 0.1, 0.05 * 0.05, 0.06 * 0.06).asDiagonal();
  shared(0, 1) = shared(1, 0) = 0.002;
  shared(0, 2) = shared(2, 0) = 0.002;

  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::LLT<Eigen::Matrix3d> shared_sqrt(shared);
  const int trials = 2000;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  ApTrack ap;
  ap.state = ApState::kActive;
  for (int t = 0; t < trials; ++t) {
    // One draw per statement: the order of a constructor's arguments is
    // unspecified, and the test must see the same draws with every compiler.
    Eigen::Vector3d z;
    for (int i = 0; i < 3; ++i) z(i) = g(rng);
    const Eigen::Vector3d e = shared_sqrt.matrixL() * z;
    ap.fixed_rays.clear();
    for (const Eigen::Isometry3d& p : poses) {
      FixedRay ray;
      const Eigen::Vector3d d = p.inverse() * ap_true;
      ray.azimuth_rad = std::atan2(d.y(), d.x()) + sigma * g(rng);
      // The pose frozen off by the common error: moved, and turned about
      // its own origin.
      ray.world_T_array = p;
      ray.world_T_array.translation() += Eigen::Vector3d(e(0), e(1), 0.0);
      ray.world_T_array.linear() = Eigen::AngleAxisd(e(2), Eigen::Vector3d::UnitZ()) * p.linear();
      ray.sigma_rad = sigma;
      ray.pose_cov = shared;
      ap.fixed_rays.push_back(ray);
    }
    // Gauss–Newton on x, y from the truth (z is not seen by azimuths).
    ap.x = {ap_true.x(), ap_true.y(), ap_true.z()};
    for (int it = 0; it < 6; ++it) {
      Eigen::Matrix2d H = Eigen::Matrix2d::Zero();
      Eigen::Vector2d b = Eigen::Vector2d::Zero();
      for (const FixedRay& ray : ap.fixed_rays) {
        const std::unique_ptr<ceres::CostFunction> cost(FixedRayFactor::Create(ray));
        double r = 0.0;
        double j[3];
        double* jac[1] = {j};
        const double* params[1] = {ap.x.data()};
        ASSERT_TRUE(cost->Evaluate(params, &r, jac));
        const Eigen::Vector2d jj(j[0], j[1]);
        H += jj * jj.transpose();
        b += jj * r;
      }
      const Eigen::Vector2d step = -H.ldlt().solve(b);
      ap.x[0] += step.x();
      ap.x[1] += step.y();
    }
    const Eigen::Vector2d err(ap.x[0] - ap_true.x(), ap.x[1] - ap_true.y());
    scatter += err * err.transpose() / trials;
  }

  // The prior at the true AP (its rays from the last trial), and the rays
  // as independent.
  ap.x = {ap_true.x(), ap_true.y(), ap_true.z()};
  const std::optional<MarginalPrior> prior = FixedRayCovariancePrior(ap, false, nullptr);
  ASSERT_TRUE(prior.has_value());
  const Eigen::Matrix2d predicted = prior->Information().topLeftCorner<2, 2>().inverse();
  for (FixedRay& ray : ap.fixed_rays) ray.pose_cov.setZero();
  const Eigen::Matrix2d independent =
      FixedRayCovariancePrior(ap, false, nullptr)->Information().topLeftCorner<2, 2>().inverse();

  // Compared along the scatter's principal axes (2000 draws: ~3% on a variance).
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> axes(scatter);
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector2d u = axes.eigenvectors().col(i);
    const double measured = u.dot(scatter * u);
    EXPECT_NEAR(u.dot(predicted * u) / measured, 1.0, 0.15) << "axis " << i;
  }
  const Eigen::Vector2d major = axes.eigenvectors().col(1);
  EXPECT_LT(major.dot(independent * major), 0.3 * major.dot(scatter * major));
}

TEST(FixedRayInformation, NoRaysOrOnlyRaysFromUnderTheApGiveNoPrior) {
  ApTrack ap;
  ap.x = {1.0, 1.0, 2.5};
  EXPECT_FALSE(FixedRayCovariancePrior(ap, true, nullptr).has_value());
  FixedRay under;
  under.world_T_array = Planar(1.05, 1.0, 0.0);
  ap.fixed_rays.push_back(under);
  EXPECT_FALSE(FixedRayCovariancePrior(ap, true, nullptr).has_value());
}

}  // namespace
}  // namespace viwid::est
