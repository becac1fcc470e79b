// Every factor's Jacobian against numeric differentiation on the manifold
// (ceres::GradientChecker) at random states, the azimuth wrap at ±π, the
// max-mixture of ambiguous bearings, and the marginal prior's r₀ / q → −q.
#include <random>

#include <ceres/gradient_checker.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include "fixtures.h"
#include "viwid/estimator/factors/bearing_factor.h"
#include "viwid/estimator/factors/fixed_ray_factor.h"
#include "viwid/estimator/factors/marginal_prior_factor.h"
#include "viwid/estimator/factors/odometry_factor.h"
#include "viwid/estimator/factors/pose_prior_factor.h"
#include "viwid/estimator/factors/position_prior_factor.h"
#include "viwid/estimator/factors/vertical_factor.h"
#include "viwid/estimator/pose.h"

namespace viwid::est {
namespace {

Eigen::Isometry3d RandomPose(std::mt19937* rng, double t_scale = 5.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond q(u(*rng), u(*rng), u(*rng), u(*rng));
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t_scale * Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
  return T;
}

Matrix6d RandomSqrtInfo(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Matrix6d M;
  for (int i = 0; i < 36; ++i) M.data()[i] = u(*rng);
  return M * M.transpose() + 2.0 * Matrix6d::Identity();
}

// Probes a cost function at the given blocks; manifold per block (may be null).
void ExpectJacobiansMatch(const ceres::CostFunction& cost, std::vector<double*> blocks,
                          const std::vector<const ceres::Manifold*>& manifolds,
                          double precision = 1e-6) {
  // GradientChecker differentiates with Ridders' method, whose default first
  // step (1e-2 relative) crosses the wrap / branch seams of the bearing
  // residual and the quaternion sign seam; start it small.
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-4;
  ceres::GradientChecker checker(&cost, &manifolds, nd);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(blocks.data(), precision, &results)) << results.error_log;
}

class FactorsTest : public ::testing::Test {
 protected:
  // The AP block's manifold for the gradient check: a linear array's
  // (ambiguous) bearing uses the AP's height as a constant (bearing_model.h),
  // so its z is held and only x, y are compared.
  const ceres::Manifold* ApManifold(bool ambiguous) const {
    return ambiguous ? ap_xy_manifold_.get() : nullptr;
  }
  std::unique_ptr<ceres::Manifold> pose_manifold_ = MakePoseManifold();
  std::unique_ptr<ceres::Manifold> ap_xy_manifold_ =
      std::make_unique<ceres::SubsetManifold>(3, std::vector<int>{2});
  std::mt19937 rng_{42};
};

TEST_F(FactorsTest, OdometryJacobiansAtRandomStates) {
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE(trial);
    PoseBlock a = ToPoseBlock(RandomPose(&rng_));
    PoseBlock b = ToPoseBlock(RandomPose(&rng_));
    // Sometimes give b the opposite quaternion sign (the same rotation).
    if (trial % 2) for (int k = 3; k < 7; ++k) b[k] = -b[k];
    std::unique_ptr<ceres::CostFunction> f(
        OdometryFactor::Create(RandomPose(&rng_, 1.0), RandomSqrtInfo(&rng_)));
    ExpectJacobiansMatch(*f, {a.data(), b.data()}, {pose_manifold_.get(), pose_manifold_.get()});
  }
}

TEST_F(FactorsTest, OdometryResidualIsZeroAtTheMeasurementAndSignInvariant) {
  const Eigen::Isometry3d Ti = RandomPose(&rng_);
  const Eigen::Isometry3d dij = RandomPose(&rng_, 1.0);
  PoseBlock a = ToPoseBlock(Ti);
  PoseBlock b = ToPoseBlock(Ti * dij);
  std::unique_ptr<ceres::CostFunction> f(OdometryFactor::Create(dij, RandomSqrtInfo(&rng_)));
  double r[6];
  const double* p[] = {a.data(), b.data()};
  ASSERT_TRUE(f->Evaluate(p, r, nullptr));
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-9);
  for (int k = 3; k < 7; ++k) b[k] = -b[k];
  ASSERT_TRUE(f->Evaluate(p, r, nullptr));
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-9);
}

TEST_F(FactorsTest, BearingJacobiansAtRandomStatesIncludingAmbiguousAndBias) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int trial = 0; trial < 30; ++trial) {
    PoseBlock pose = ToPoseBlock(RandomPose(&rng_));
    std::array<double, 3> ap = {u(rng_), u(rng_), u(rng_)};
    double bias = 0.05 * u(rng_);
    BearingConstants c;
    c.k_T_array = RandomPose(&rng_, 0.5);
    c.sigma_rad = 0.07;
    c.ambiguous = trial % 3 == 0;
    // Keep the residual away from the ±π discontinuity of the wrap (and of
    // the max-mixture's branch switch) so numeric differences are defined.
    const Eigen::Isometry3d wa = ToIsometry(pose) * c.k_T_array;
    const double h = PredictBearing(wa, Eigen::Vector3d(ap[0], ap[1], ap[2]), c.ambiguous);
    c.azimuth_rad = WrapAngle(h + 0.4 * u(rng_));
    std::unique_ptr<ceres::CostFunction> f(BearingFactor::Create(c));
    ExpectJacobiansMatch(*f, {pose.data(), ap.data()}, {pose_manifold_.get(), ApManifold(c.ambiguous)});
    std::unique_ptr<ceres::CostFunction> fb(BearingFactor::CreateWithBias(c));
    ExpectJacobiansMatch(*fb, {pose.data(), ap.data(), &bias},
                         {pose_manifold_.get(), ApManifold(c.ambiguous), nullptr});
  }
}

TEST_F(FactorsTest, LinearArrayBearingIsTheConeAngle) {
  // An AP 2.5 m above the array, 4 m away horizontally at 60° azimuth. A
  // linear array (ambiguous bearing) reports asin(cos(elevation)·sin 60°) =
  // 47.26°, in either half; a square array reports the azimuth, 60°.
  PoseBlock pose = ToPoseBlock(Eigen::Isometry3d::Identity());
  const double az = M_PI / 3.0;
  std::array<double, 3> ap = {4.0 * std::cos(az), 4.0 * std::sin(az), 2.5};
  const double cone = std::asin(std::sin(az) * 4.0 / std::hypot(4.0, 2.5));
  EXPECT_NEAR(cone * 180.0 / M_PI, 47.26, 0.01);
  const double* p[] = {pose.data(), ap.data()};
  auto residual = [&](double z, bool ambiguous) {
    BearingConstants c;
    c.sigma_rad = 1.0;
    c.azimuth_rad = z;
    c.ambiguous = ambiguous;
    std::unique_ptr<ceres::CostFunction> f(BearingFactor::Create(c));
    double r = 0.0;
    EXPECT_TRUE(f->Evaluate(p, &r, nullptr));
    return r;
  };
  EXPECT_NEAR(residual(cone, true), 0.0, 1e-9);
  EXPECT_NEAR(residual(M_PI - cone, true), 0.0, 1e-9);  // the mirror branch
  EXPECT_NEAR(residual(az, true), cone - az, 1e-9);     // the azimuth is 12.7° off
  EXPECT_NEAR(residual(az, false), 0.0, 1e-9);
  const Eigen::Vector3d x(ap[0], ap[1], ap[2]);
  EXPECT_NEAR(PredictBearing(Eigen::Isometry3d::Identity(), x, true), cone, 1e-9);
  EXPECT_NEAR(BearingResidual(Eigen::Isometry3d::Identity(), x, cone, true), 0.0, 1e-9);
  // At the array's height the cone angle is the folded azimuth.
  const Eigen::Vector3d level(-4.0, 3.0, 0.0);
  EXPECT_NEAR(PredictBearing(Eigen::Isometry3d::Identity(), level, true),
              std::asin(std::sin(std::atan2(3.0, -4.0))), 1e-9);
  // The fixed-pose ray uses the same model.
  FixedRay ray;
  ray.azimuth_rad = cone;
  ray.sigma_rad = 1.0;
  ray.ambiguous = true;
  std::unique_ptr<ceres::CostFunction> fr(FixedRayFactor::Create(ray));
  double r = 1.0;
  const double* pa[] = {ap.data()};
  ASSERT_TRUE(fr->Evaluate(pa, &r, nullptr));
  EXPECT_NEAR(r, 0.0, 1e-9);
  // Its Jacobian near the linear array's axis stays finite and exact.
  std::array<double, 3> axis = {0.01, 5.0, 0.0};
  BearingConstants c;
  c.ambiguous = true;
  c.azimuth_rad = 1.4;
  std::unique_ptr<ceres::CostFunction> f(BearingFactor::Create(c));
  ExpectJacobiansMatch(*f, {pose.data(), axis.data()}, {pose_manifold_.get(), ApManifold(true)});
  // The AP's height is a constant of the linear array's model: no pull on z
  // (the pose's own z still enters).
  double r0 = 0.0;
  double j_pose[7];
  double j_ap[3];
  double* jacobians[] = {j_pose, j_ap};
  const double* pa2[] = {pose.data(), ap.data()};
  ASSERT_TRUE(f->Evaluate(pa2, &r0, jacobians));
  EXPECT_EQ(j_ap[2], 0.0);
  EXPECT_NE(j_ap[0], 0.0);
  EXPECT_NE(j_pose[2], 0.0);
}

TEST_F(FactorsTest, BearingResidualWrapsAtPlusMinusPi) {
  // AP straight behind the array: predicted azimuth π (or −π + 0).
  PoseBlock pose = ToPoseBlock(Eigen::Isometry3d::Identity());
  BearingConstants c;
  c.sigma_rad = 1.0;
  std::array<double, 3> ap = {-5.0, 0.01, 0.0};  // h = π − 0.002
  for (double z : {M_PI - 0.01, -M_PI + 0.01, -M_PI + 0.2, M_PI}) {
    c.azimuth_rad = z;
    std::unique_ptr<ceres::CostFunction> f(BearingFactor::Create(c));
    double r = 0.0;
    const double* p[] = {pose.data(), ap.data()};
    ASSERT_TRUE(f->Evaluate(p, &r, nullptr));
    const double h = std::atan2(0.01, -5.0);
    const double expected = std::remainder(h - z, 2.0 * M_PI);
    EXPECT_NEAR(r, expected, 1e-12) << "z=" << z;
    EXPECT_LE(std::abs(r), M_PI);
    // Jacobian near the wrap (residual ±0.01.. away from ±π): still exact.
    ExpectJacobiansMatch(*f, {pose.data(), ap.data()}, {pose_manifold_.get(), nullptr});
  }
  // Residual just across the seam: h = π − 0.002, z = −π + 0.003 → r = −0.005.
  c.azimuth_rad = -M_PI + 0.003;
  std::unique_ptr<ceres::CostFunction> f(BearingFactor::Create(c));
  double r = 0.0;
  const double* p[] = {pose.data(), ap.data()};
  ASSERT_TRUE(f->Evaluate(p, &r, nullptr));
  const double h = std::atan2(0.01, -5.0);
  EXPECT_NEAR(r, h - c.azimuth_rad - 2.0 * M_PI, 1e-12);
  EXPECT_NEAR(r, -0.005, 1e-5);
}

TEST_F(FactorsTest, AmbiguousBearingUsesTheNearerBranch) {
  PoseBlock pose = ToPoseBlock(Eigen::Isometry3d::Identity());
  std::array<double, 3> ap = {-3.0, 1.0, 0.0};  // true azimuth ≈ 161.6°, behind
  const double h = std::atan2(1.0, -3.0);
  BearingConstants c;
  c.sigma_rad = 1.0;
  c.ambiguous = true;
  c.azimuth_rad = M_PI - h + 0.02;  // the front image (≈ 18.4°) plus an error
  std::unique_ptr<ceres::CostFunction> f(BearingFactor::Create(c));
  double r = 0.0;
  const double* p[] = {pose.data(), ap.data()};
  ASSERT_TRUE(f->Evaluate(p, &r, nullptr));
  // The prediction is the folded (cone) angle π − h ≈ 18.4°, so the report's
  // error appears with its own sign whichever half the AP is in (a linear
  // array's bias acts on its report alike for front and back).
  EXPECT_NEAR(r, -0.02, 1e-9);
  c.ambiguous = false;
  std::unique_ptr<ceres::CostFunction> g(BearingFactor::Create(c));
  ASSERT_TRUE(g->Evaluate(p, &r, nullptr));
  EXPECT_GT(std::abs(r), 2.0);  // without the flag the front image is far off
}

TEST_F(FactorsTest, FixedRayJacobians) {
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int trial = 0; trial < 20; ++trial) {
    FixedRay ray;
    ray.world_T_array = RandomPose(&rng_);
    std::array<double, 3> ap = {u(rng_), u(rng_), u(rng_)};
    const double h = PredictBearing(ray.world_T_array, Eigen::Vector3d(ap[0], ap[1], ap[2]));
    ray.azimuth_rad = WrapAngle(h + 0.05 * u(rng_));
    ray.ambiguous = trial % 2 == 0;
    double bias = 0.01 * u(rng_);
    std::unique_ptr<ceres::CostFunction> f(FixedRayFactor::Create(ray));
    ExpectJacobiansMatch(*f, {ap.data()}, {ApManifold(ray.ambiguous)});
    std::unique_ptr<ceres::CostFunction> fb(FixedRayFactor::CreateWithBias(ray));
    ExpectJacobiansMatch(*fb, {ap.data(), &bias}, {ApManifold(ray.ambiguous), nullptr});
  }
}

TEST_F(FactorsTest, VerticalFactorJacobiansAtRandomStates) {
  // Against central differences through the manifold's Plus, with an
  // absolute tolerance: the yaw column is zero by construction, where
  // GradientChecker's relative error compares rounding noise with noise.
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE(trial);
    PoseBlock x = ToPoseBlock(RandomPose(&rng_));
    std::unique_ptr<ceres::CostFunction> f(
        VerticalFactor::Create(RandomPose(&rng_), trial % 2 == 0 ? 0.01 : 0.0, 0.003));
    Eigen::Matrix<double, 4, 7, Eigen::RowMajor> J;
    Eigen::Vector4d r;
    const double* p[] = {x.data()};
    double* jac[] = {J.data()};
    ASSERT_TRUE(f->Evaluate(p, r.data(), jac));
    Eigen::Matrix<double, 7, 6, Eigen::RowMajor> P;
    ASSERT_TRUE(pose_manifold_->PlusJacobian(x.data(), P.data()));
    const Eigen::Matrix<double, 4, 6> analytic = J * P;
    for (int k = 0; k < 6; ++k) {
      const double h = 1e-6;
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      PoseBlock xp, xm;
      d[k] = h;
      pose_manifold_->Plus(x.data(), d.data(), xp.data());
      d[k] = -h;
      pose_manifold_->Plus(x.data(), d.data(), xm.data());
      Eigen::Vector4d rp, rm;
      const double* pp[] = {xp.data()};
      const double* pm[] = {xm.data()};
      ASSERT_TRUE(f->Evaluate(pp, rp.data(), nullptr));
      ASSERT_TRUE(f->Evaluate(pm, rm.data(), nullptr));
      const Eigen::Vector4d numeric = (rp - rm) / (2.0 * h);
      EXPECT_LT((numeric - analytic.col(k)).norm(), 1e-5 * std::max(1.0, numeric.norm()))
          << "column " << k;
    }
    // Yaw (rotation about the world z: the left perturbation's z) does not enter.
    EXPECT_LT(analytic.col(5).norm(), 1e-9);
  }
}

TEST_F(FactorsTest, VerticalFactorSeesHeightAndTiltButNotYawOrXy) {
  // The odometry pose: pitched 5° up a ramp, 0.7 m up.
  Eigen::Isometry3d odom = Eigen::Isometry3d::Identity();
  odom.linear() = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(-5.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  odom.translation() = Eigen::Vector3d(1.0, 2.0, 0.7);
  std::unique_ptr<ceres::CostFunction> f(VerticalFactor::Create(odom, 0.01, 0.003));
  auto residual_norm = [&](const Eigen::Isometry3d& world_T_body) {
    PoseBlock x = ToPoseBlock(world_T_body);
    const double* p[] = {x.data()};
    Eigen::Vector4d r;
    EXPECT_TRUE(f->Evaluate(p, r.data(), nullptr));
    return r.norm();
  };
  // Any x, y and yaw about the world's z with the odometry's z and tilt: 0.
  Eigen::Isometry3d moved = odom;
  moved.linear() = Eigen::AngleAxisd(1.3, Eigen::Vector3d::UnitZ()) * odom.linear();
  moved.translation() = Eigen::Vector3d(-4.0, 7.0, 0.7);
  EXPECT_NEAR(residual_norm(moved), 0.0, 1e-9);
  // 2 cm higher: 2 σ.
  Eigen::Isometry3d up = moved;
  up.translation().z() += 0.02;
  EXPECT_NEAR(residual_norm(up), 2.0, 1e-6);
  // Tilted by a further 0.3° about the body x axis: ≈ 0.3°/σ_tilt.
  Eigen::Isometry3d tilted = moved;
  tilted.linear() = moved.linear() * Eigen::AngleAxisd(0.3 * M_PI / 180.0, Eigen::Vector3d::UnitX());
  EXPECT_NEAR(residual_norm(tilted), 0.3 * M_PI / 180.0 / 0.003, 0.02);
  // Gravity only (σ_z ≤ 0): the height is free.
  std::unique_ptr<ceres::CostFunction> g(VerticalFactor::Create(odom, 0.0, 0.003));
  PoseBlock x = ToPoseBlock(up);
  const double* p[] = {x.data()};
  Eigen::Vector4d r;
  ASSERT_TRUE(g->Evaluate(p, r.data(), nullptr));
  EXPECT_NEAR(r.norm(), 0.0, 1e-9);
}

TEST_F(FactorsTest, PosePriorAndPositionPriorJacobians) {
  for (int trial = 0; trial < 10; ++trial) {
    PoseBlock pose = ToPoseBlock(RandomPose(&rng_));
    if (trial % 2) for (int k = 3; k < 7; ++k) pose[k] = -pose[k];
    std::unique_ptr<ceres::CostFunction> f(PosePriorFactor::Create(RandomPose(&rng_), RandomSqrtInfo(&rng_)));
    ExpectJacobiansMatch(*f, {pose.data()}, {pose_manifold_.get()});
    std::array<double, 3> x = {1.0, -2.0, 0.5};
    Eigen::Matrix3d S = RandomSqrtInfo(&rng_).topLeftCorner<3, 3>();
    std::unique_ptr<ceres::CostFunction> g(PositionPriorFactor::Create(Eigen::Vector3d(0.3, 0.1, 2.0), S));
    ExpectJacobiansMatch(*g, {x.data()}, {nullptr});
  }
}

MarginalPrior RandomPrior(std::mt19937* rng, const PoseBlock& pose_lin, const std::array<double, 3>& ap_lin) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MarginalPrior p;
  p.keys = {{BlockKind::kPose, 7}, {BlockKind::kAp, 2}};
  p.types = {BlockType::kPose, BlockType::kEuclidean};
  p.ambient = {7, 3};
  p.linearization_point = {std::vector<double>(pose_lin.begin(), pose_lin.end()),
                           std::vector<double>(ap_lin.begin(), ap_lin.end())};
  p.A.resize(9, 9);
  for (int i = 0; i < 81; ++i) p.A.data()[i] = u(*rng);
  p.r0.resize(9);
  for (int i = 0; i < 9; ++i) p.r0[i] = u(*rng);
  return p;
}

TEST_F(FactorsTest, MarginalPriorResidualIsR0AtTheLinearizationPointAndUnderQToMinusQ) {
  PoseBlock pose = ToPoseBlock(RandomPose(&rng_));
  std::array<double, 3> ap = {1.0, 2.0, 2.5};
  const MarginalPrior prior = RandomPrior(&rng_, pose, ap);
  std::unique_ptr<ceres::CostFunction> f(MarginalPriorFactor::Create(prior));
  Eigen::VectorXd r(9);
  const double* p[] = {pose.data(), ap.data()};
  ASSERT_TRUE(f->Evaluate(p, r.data(), nullptr));
  EXPECT_LT((r - prior.r0).norm(), 1e-12);
  // The same rotation with the opposite quaternion sign: the same residual.
  PoseBlock neg = pose;
  for (int k = 3; k < 7; ++k) neg[k] = -neg[k];
  const double* pn[] = {neg.data(), ap.data()};
  ASSERT_TRUE(f->Evaluate(pn, r.data(), nullptr));
  EXPECT_LT((r - prior.r0).norm(), 1e-12);
  // Away from the linearization point, q and −q still agree (and differ from r₀).
  PoseBlock moved = ToPoseBlock(ToIsometry(pose) * testing::Planar(0.1, 0.0, 0.2));
  PoseBlock moved_neg = moved;
  for (int k = 3; k < 7; ++k) moved_neg[k] = -moved_neg[k];
  Eigen::VectorXd r1(9), r2(9);
  const double* pm[] = {moved.data(), ap.data()};
  const double* pmn[] = {moved_neg.data(), ap.data()};
  ASSERT_TRUE(f->Evaluate(pm, r1.data(), nullptr));
  ASSERT_TRUE(f->Evaluate(pmn, r2.data(), nullptr));
  EXPECT_LT((r1 - r2).norm(), 1e-12);
  EXPECT_GT((r1 - prior.r0).norm(), 1e-3);
}

TEST_F(FactorsTest, MarginalPriorJacobiansAtRandomStatesAndBothSigns) {
  for (int trial = 0; trial < 10; ++trial) {
    const PoseBlock lin = ToPoseBlock(RandomPose(&rng_));
    const std::array<double, 3> ap_lin = {0.5, 1.5, 2.5};
    const MarginalPrior prior = RandomPrior(&rng_, lin, ap_lin);
    std::unique_ptr<ceres::CostFunction> f(MarginalPriorFactor::Create(prior));
    // Evaluate near (and, for some trials, far from) the linearization point.
    const double spread = trial < 5 ? 0.2 : 1.0;
    PoseBlock x = ToPoseBlock(ToIsometry(lin) * RandomPose(&rng_, spread));
    if (trial % 2) for (int k = 3; k < 7; ++k) x[k] = -x[k];
    std::array<double, 3> ap = {0.7, 1.2, 2.4};
    ExpectJacobiansMatch(*f, {x.data(), ap.data()}, {pose_manifold_.get(), nullptr});
  }
}

TEST_F(FactorsTest, QuaternionMinusIsConsistentWithTheManifoldPlus) {
  const ceres::EigenQuaternionManifold m;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Quaterniond x(RandomPose(&rng_).rotation());
    std::uniform_real_distribution<double> u(-0.7, 0.7);
    const Eigen::Vector3d delta(u(rng_), u(rng_), u(rng_));
    Eigen::Quaterniond y;
    m.Plus(x.coeffs().data(), delta.data(), y.coeffs().data());
    EXPECT_LT((QuaternionMinus(y, x) - delta).norm(), 1e-12);
    Eigen::Quaterniond yn(-y.w(), -y.x(), -y.y(), -y.z());
    EXPECT_LT((QuaternionMinus(yn, x) - delta).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace viwid::est
