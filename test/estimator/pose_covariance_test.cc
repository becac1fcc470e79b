// PoseOutput::covariance: the conventions (pose_covariance.h) against
// numeric perturbation, the marginal (block_covariance.h) against
// ceres::Covariance, and the published covariance in runs.
#include <gtest/gtest.h>

#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <ceres/normal_prior.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "fixtures.h"
#include "viwid/estimator/block_covariance.h"
#include "viwid/estimator/factors/bearing_factor.h"
#include "viwid/estimator/factors/odometry_factor.h"
#include "viwid/estimator/factors/pose_prior_factor.h"
#include "viwid/estimator/factors/position_prior_factor.h"
#include "viwid/estimator/pose_covariance.h"
#include "viwid/estimator/smoother.h"

namespace viwid::est {
namespace {

using testing::ApName;
using testing::CirclePose;
using testing::TrueAzimuth;

Eigen::Isometry3d RandomPose(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(u(*rng), u(*rng), u(*rng), u(*rng)).normalized().toRotationMatrix();
  T.translation() = 3.0 * Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
  return T;
}

// The published convention measured directly: T' = T·Exp(ξ), ξ = [ρ; θ] in
// the body frame (first order: ρ = Rᵀ(t' − t), θ = Log(RᵀR')).
Vector6d BodyPerturbation(const Eigen::Isometry3d& T, const Eigen::Isometry3d& T_perturbed) {
  const Eigen::Isometry3d D = T.inverse() * T_perturbed;
  const Eigen::AngleAxisd aa(D.linear());
  Vector6d xi;
  xi << D.translation(), aa.angle() * aa.axis();
  return xi;
}

// Central differences of a map from a 6-vector perturbation to ξ.
template <typename F>
Matrix6d NumericJacobian(const F& xi_of) {
  const double h = 1e-6;
  Matrix6d J;
  for (int i = 0; i < 6; ++i) {
    Vector6d d = Vector6d::Zero();
    d[i] = h;
    J.col(i) = (xi_of(d) - xi_of(-d)) / (2.0 * h);
  }
  return J;
}

TEST(PoseCovariance, TangentToBodyJacobianMatchesTheManifoldsPlus) {
  // Perturb with Ceres' own Plus (whatever its convention), measure in the
  // published one: this is what pins the left / half-angle reading of
  // EigenQuaternionManifold.
  const std::unique_ptr<ceres::Manifold> manifold = MakePoseManifold();
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const PoseBlock x = ToPoseBlock(RandomPose(&rng));
    const Eigen::Isometry3d T = ToIsometry(x);
    const Matrix6d numeric = NumericJacobian([&](const Vector6d& d) {
      PoseBlock y;
      EXPECT_TRUE(manifold->Plus(x.data(), d.data(), y.data()));
      return BodyPerturbation(T, ToIsometry(y));
    });
    EXPECT_LT((numeric - TangentToBodyJacobian(x.data())).cwiseAbs().maxCoeff(), 1e-6) << trial;
  }
}

TEST(PoseCovariance, IncrementToBodyJacobianMatchesTheOdometryConvention) {
  // odometry_buffer.h: t' = t + δt (δt in the increment's start frame),
  // R' = R·Exp(δφ).
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d D = RandomPose(&rng);
    const Matrix6d numeric = NumericJacobian([&](const Vector6d& d) {
      Eigen::Isometry3d P = D;
      P.translation() += d.head<3>();
      P.linear() = D.linear() * Eigen::AngleAxisd(d.tail<3>().norm(), d.tail<3>().normalized())
                                    .toRotationMatrix();
      return BodyPerturbation(D, P);
    });
    EXPECT_LT((numeric - IncrementToBodyJacobian(D)).cwiseAbs().maxCoeff(), 1e-6) << trial;
  }
}

TEST(PoseCovariance, TransportCarriesAKeyframePerturbationToTheComposedPose) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d Tk = RandomPose(&rng);
    const Eigen::Isometry3d D = RandomPose(&rng);
    const Matrix6d numeric = NumericJacobian([&](const Vector6d& xi) {
      Eigen::Isometry3d E = Eigen::Isometry3d::Identity();  // Exp(ξ) to first order
      E.translation() = xi.head<3>();
      E.linear() = Eigen::AngleAxisd(xi.tail<3>().norm(), xi.tail<3>().normalized()).toRotationMatrix();
      return BodyPerturbation(Tk * D, Tk * E * D);
    });
    EXPECT_LT((numeric - BodyPerturbationTransport(D)).cwiseAbs().maxCoeff(), 1e-6) << trial;
  }
}

TEST(PoseCovariance, PublishedCovarianceAddsTheIncrementsAndRefusesUnusableInput) {
  RelativeMotion since;
  since.i_T_j = testing::Planar(1.0, 0.0, 0.0);
  since.covariance = Matrix6d::Identity() * 1e-4;
  const Matrix6d Sk = Matrix6d::Identity() * 1e-2;
  const std::optional<Matrix6d> c = PublishedPoseCovariance(Sk, since);
  ASSERT_TRUE(c.has_value());
  // 1 m straight ahead: the keyframe's yaw variance moves the pose sideways
  // by 1 m × σ_yaw, on top of its own y variance and the increment's.
  EXPECT_NEAR((*c)(1, 1), 1e-2 + 1e-2 + 1e-4, 1e-12);
  EXPECT_NEAR((*c)(0, 0), 1e-2 + 1e-4, 1e-12);
  EXPECT_NEAR((*c)(5, 5), 1e-2 + 1e-4, 1e-12);
  Matrix6d bad = Sk;
  bad(0, 0) = std::nan("");
  EXPECT_FALSE(PublishedPoseCovariance(bad, since).has_value());
  EXPECT_FALSE(PublishedPoseCovariance(-Sk, since).has_value());
}

// A chain of poses with odometry, an anchor on the first, an AP seen by all
// (Cauchy): the smoother's factors, small.
struct ChainProblem {
  std::vector<PoseBlock> poses;
  std::array<double, 3> ap{{3.0, 2.0, 2.5}};
  std::unique_ptr<ceres::Manifold> manifold = MakePoseManifold();
  ceres::CauchyLoss loss{1.0};
  std::unique_ptr<ceres::Problem> problem;

  explicit ChainProblem(bool anchored) {
    ceres::Problem::Options po;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem = std::make_unique<ceres::Problem>(po);
    std::mt19937 rng(4);
    std::normal_distribution<double> n(0.0, 0.02);
    for (int k = 0; k < 12; ++k) poses.push_back(ToPoseBlock(CirclePose(2.0 * k)));
    for (PoseBlock& p : poses) problem->AddParameterBlock(p.data(), 7, manifold.get());
    problem->AddParameterBlock(ap.data(), 3);
    if (anchored) {
      problem->AddResidualBlock(
          PosePriorFactor::Create(ToIsometry(poses[0]), Matrix6d::Identity() / 1e-3), nullptr,
          poses[0].data());
    }
    Matrix6d cov = Matrix6d::Identity() * 1e-3;
    for (size_t k = 1; k < poses.size(); ++k) {
      const Eigen::Isometry3d rel = ToIsometry(poses[k - 1]).inverse() * ToIsometry(poses[k]);
      problem->AddResidualBlock(OdometryFactor::Create(rel, SqrtInformation(cov)), nullptr,
                                poses[k - 1].data(), poses[k].data());
    }
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    S(2, 2) = 1.0;
    problem->AddResidualBlock(PositionPriorFactor::Create(Eigen::Vector3d(0, 0, 2.5), S), nullptr,
                              ap.data());
    for (PoseBlock& p : poses) {
      BearingConstants c;
      c.azimuth_rad = TrueAzimuth(ToIsometry(p), Eigen::Isometry3d::Identity(),
                                  Eigen::Vector3d(ap[0], ap[1], ap[2])) + n(rng);
      c.sigma_rad = 0.05;
      problem->AddResidualBlock(BearingFactor::Create(c), &loss, p.data(), ap.data());
    }
    // Move off the measurements so the losses and linearization matter.
    for (PoseBlock& p : poses) p[1] += n(rng);
    ap[0] += 0.3;
  }
  std::vector<double*> Order(size_t target) {
    std::vector<double*> order;
    for (size_t k = 0; k < poses.size(); ++k)
      if (k != target) order.push_back(poses[k].data());
    order.push_back(ap.data());
    order.push_back(poses[target].data());
    return order;
  }
};

TEST(BlockCovariance, MatchesCeresCovarianceOnAPoseChainWithAnAp) {
  ChainProblem c(true);
  for (size_t target : {size_t{11}, size_t{5}, size_t{0}}) {
    const std::optional<Eigen::MatrixXd> ours =
        LastBlockMarginalCovariance(c.problem.get(), c.Order(target));
    ASSERT_TRUE(ours.has_value());
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::SPARSE_QR;
    ceres::Covariance reference(co);
    const double* x = c.poses[target].data();
    const std::vector<std::pair<const double*, const double*>> pairs = {{x, x}};
    ASSERT_TRUE(reference.Compute(pairs, c.problem.get()));
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> ref;
    ASSERT_TRUE(reference.GetCovarianceBlockInTangentSpace(x, x, ref.data()));
    EXPECT_LT((*ours - Eigen::MatrixXd(ref)).norm(), 1e-9 * ref.norm()) << target;
  }
}

TEST(BlockCovariance, RefusesAGaugeFreeProblemAndAnIncompleteOrder) {
  ChainProblem free(false);  // no anchor: the SE(3) gauge is unobserved
  EXPECT_FALSE(LastBlockMarginalCovariance(free.problem.get(), free.Order(11)).has_value());
  ChainProblem c(true);
  std::vector<double*> order = c.Order(11);
  order.erase(order.begin());  // would silently hold pose 0 constant
  EXPECT_FALSE(LastBlockMarginalCovariance(c.problem.get(), order).has_value());
  order = c.Order(11);
  order[1] = order[0];  // a duplicate
  EXPECT_FALSE(LastBlockMarginalCovariance(c.problem.get(), order).has_value());
}

// A block the caller does not know of (in the smoother: an AP the marginal
// prior still references after a failed Marginalize) is in the order taken
// from the problem, and the marginal is still ceres::Covariance's.
TEST(BlockCovariance, PoseChainOrderTakesEveryBlockFromTheProblem) {
  ChainProblem c(true);
  double stray[2] = {0.5, -0.2};
  c.problem->AddResidualBlock(new ceres::NormalPrior(Eigen::Matrix2d::Identity() * 10.0,
                                                     Eigen::Vector2d::Zero()),
                              nullptr, stray);
  std::vector<double*> poses;
  for (PoseBlock& p : c.poses) poses.push_back(p.data());
  const std::vector<double*> order = PoseChainOrder(c.problem.get(), poses);
  ASSERT_EQ(order.size(), poses.size() + 2);  // the AP and the stray block
  EXPECT_EQ(order.back(), poses.back());
  const std::optional<Eigen::MatrixXd> ours = LastBlockMarginalCovariance(c.problem.get(), order);
  ASSERT_TRUE(ours.has_value());
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance reference(co);
  const double* x = poses.back();
  const std::vector<std::pair<const double*, const double*>> pairs = {{x, x}};
  ASSERT_TRUE(reference.Compute(pairs, c.problem.get()));
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> ref;
  ASSERT_TRUE(reference.GetCovarianceBlockInTangentSpace(x, x, ref.data()));
  EXPECT_LT((*ours - Eigen::MatrixXd(ref)).norm(), 1e-9 * ref.norm());
  // The newest pose held constant: no order (not another block's marginal).
  c.problem->SetParameterBlockConstant(poses.back());
  EXPECT_TRUE(PoseChainOrder(c.problem.get(), poses).empty());
}

// A rank test relative to the largest pivot of H would refuse this: a
// metres-scale pose next to a block known to 1e-8 (information 1e16, pose
// pivots ~1, below 1e-13·1e16). The blocks are independent, so the pose's
// marginal is what it is without the tiny block.
TEST(BlockCovariance, AcceptsABadlyScaledButWellPosedProblem) {
  const std::unique_ptr<ceres::Manifold> manifold = MakePoseManifold();
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  const Eigen::Isometry3d T = CirclePose(3.0);
  PoseBlock pose = ToPoseBlock(T);
  double tiny = 0.0;
  const auto build = [&](ceres::Problem* problem, bool with_tiny) {
    problem->AddParameterBlock(pose.data(), 7, manifold.get());
    problem->AddResidualBlock(PosePriorFactor::Create(T, Matrix6d::Identity()), nullptr,
                              pose.data());
    if (with_tiny) {
      problem->AddResidualBlock(new ceres::NormalPrior(Eigen::MatrixXd::Constant(1, 1, 1e8),
                                                       Eigen::VectorXd::Zero(1)),
                                nullptr, &tiny);
    }
  };
  ceres::Problem alone(po);
  build(&alone, false);
  const std::optional<Eigen::MatrixXd> ref = LastBlockMarginalCovariance(&alone, {pose.data()});
  ASSERT_TRUE(ref.has_value());
  ceres::Problem both(po);
  build(&both, true);
  const std::optional<Eigen::MatrixXd> ours =
      LastBlockMarginalCovariance(&both, {&tiny, pose.data()});
  ASSERT_TRUE(ours.has_value());
  EXPECT_LT((*ours - *ref).norm(), 1e-9 * ref->norm());
}

bool IsSymmetricPositiveDefinite(const Matrix6d& m) {
  return m.allFinite() && (m - m.transpose()).cwiseAbs().maxCoeff() == 0.0 &&
         Eigen::SelfAdjointEigenSolver<Matrix6d>(m).eigenvalues().minCoeff() > 0.0;
}

// The smoke test's circle (estimator_smoke_test.cc) through an Estimator.
struct CircleRun {
  EstimatorOptions options;
  std::vector<OdometrySample> odometry;
  std::vector<std::vector<BearingMeasurement>> bearings;  // per odometry sample
  CircleRun(double duration_s, bool with_bearings) {
    options.window_s = 10.0;
    const std::vector<Eigen::Vector3d> aps = {{3, 3, 2.5}, {-3, 2, 2.5}, {2, -6, 2.5}, {-4, -5, 2.5}};
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.03);
    const double dt = 0.05;
    for (int k = 0; k * dt <= duration_s; ++k) {
      const double t = k * dt;
      OdometrySample s;
      s.t_ns = static_cast<int64_t>(std::llround(t * 1e9));
      s.odom_T_body = CirclePose(t);
      odometry.push_back(s);
      bearings.emplace_back();
      if (!with_bearings || k % 2 != 0) continue;
      for (int j = 0; j < 4; ++j) {
        BearingMeasurement b;
        b.t_ns = s.t_ns;
        b.ap_id = ApName(j);
        b.azimuth_rad = WrapAngle(TrueAzimuth(s.odom_T_body, options.body_T_array, aps[j]) + noise(rng));
        bearings.back().push_back(b);
      }
    }
  }
};

TEST(PublishedCovariance, UnknownBeforeTheFirstSolveThenSymmetricPositiveDefinite) {
  const CircleRun run(40.0, true);
  Estimator est(run.options);
  size_t with = 0;
  for (size_t k = 0; k < run.odometry.size(); ++k) {
    const PoseOutput out = est.AddOdometry(run.odometry[k]);
    for (const BearingMeasurement& b : run.bearings[k]) est.AddBearing(b);
    if (est.Stats().solves == 0) {
      EXPECT_FALSE(out.covariance.has_value()) << k;
      continue;
    }
    ASSERT_TRUE(out.covariance.has_value()) << k;
    EXPECT_TRUE(IsSymmetricPositiveDefinite(*out.covariance)) << k;
    ++with;
  }
  EXPECT_GT(with, run.odometry.size() - 20);
  EXPECT_GT(est.Stats().num_aps_active, 0u);
  // A sample refused (out of order) is not on the composed odometry: unknown.
  InputResult r = InputResult::kAccepted;
  const PoseOutput stale = est.AddOdometry(run.odometry[run.odometry.size() / 2], &r);
  EXPECT_EQ(r, InputResult::kRejectedOutOfOrder);
  EXPECT_FALSE(stale.covariance.has_value());
}

// The smoother's wiring: at the keyframe sample right after a solve the
// published covariance is the NEWEST keyframe's tangent marginal from
// ceres::Covariance on the window problem, carried to the body frame by
// J = diag(Rᵀ, 2Rᵀ), plus what the odometry composer gives for an empty
// interval (its floors; Δ = identity, so no transport). Checked while the
// window fills: until the first marginalization the window problem after
// AfterKeyframe is the solve's problem (later, keyframes leaving with their
// bearings turned into fixed rays change it).
TEST(PublishedCovariance, IsTheNewestKeyframesWindowMarginalInTheBodyFrame) {
  const CircleRun run(30.0, true);
  EstimatorOptions options = run.options;
  options.window_s = 60.0;  // no marginalization in this run
  Smoother sm(options, EstimatorTuning());
  uint64_t solves = 0;
  int checked = 0;
  for (size_t k = 0; k < run.odometry.size(); ++k) {
    const PoseOutput out = sm.AddOdometry(run.odometry[k], nullptr);
    for (const BearingMeasurement& b : run.bearings[k]) sm.AddBearing(b);
    const bool solved = sm.Stats().solves != solves;
    solves = sm.Stats().solves;
    if (!solved || sm.Stats().keyframes_marginalized > 0 || sm.Stats().num_aps_active == 0) {
      continue;
    }
    const Keyframe& kf = sm.keyframes().back();
    ASSERT_EQ(kf.t_ns, run.odometry[k].t_ns);  // the sample is the keyframe's
    ASSERT_TRUE(out.covariance.has_value()) << k;
    const auto body_marginal = [&](const Keyframe& f) {
      Eigen::Matrix<double, 6, 6, Eigen::RowMajor> tangent;
      const double* x = f.x.data();
      EXPECT_TRUE(sm.WithWindowCovariance({x}, [&](const ceres::Covariance& c) {
        EXPECT_TRUE(c.GetCovarianceBlockInTangentSpace(x, x, tangent.data()));
      }));
      const Eigen::Matrix3d R = ToIsometry(f.x).linear();
      Matrix6d J = Matrix6d::Zero();
      J.topLeftCorner<3, 3>() = R.transpose();
      J.bottomRightCorner<3, 3>() = 2.0 * R.transpose();
      return Matrix6d(J * Matrix6d(tangent) * J.transpose());
    };
    OdometrySample start;
    start.t_ns = kf.t_ns;
    start.odom_T_body = kf.odom_T_body;
    const Matrix6d floors = IncrementComposer(start, options).Result().covariance;
    const Matrix6d published = *out.covariance - floors;
    const Matrix6d expected = body_marginal(kf);
    // Sparse QR on J against our Cholesky of JᵀJ on a window with no
    // marginal prior (only the first pose anchored): 6e-6 relative with one
    // AP, up to 7e-4 with three (the conditioning squared). Skipping J is an
    // O(1) error (R, and 4× on the rotation block); the previous keyframe's
    // marginal differs by ≥ 2.4% here, and the test checks it can tell.
    const double tolerance = 2e-3 * expected.norm();
    EXPECT_LT((published - expected).norm(), tolerance) << k;
    const Matrix6d previous = body_marginal(sm.keyframes()[sm.keyframes().size() - 2]);
    EXPECT_GT((published - previous).norm(), 5.0 * tolerance) << k;
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

TEST(PublishedCovariance, GrowsWithTheOdometrySinceTheNewestKeyframe) {
  // Odometry only: between two solves every sample moves 2.5 cm further from
  // the keyframe; its position variance must grow at every sample, and the
  // daemon's order (CorrectedPose before AddOdometry) must give the same.
  const CircleRun run(30.0, false);
  Estimator est(run.options);
  uint64_t solves = 0;
  double previous_trace = -1.0;
  int compared = 0, grew = 0;
  for (const OdometrySample& s : run.odometry) {
    const PoseOutput before = est.CorrectedPose(s);
    const PoseOutput out = est.AddOdometry(s);
    const bool solved = est.Stats().solves != solves;
    solves = est.Stats().solves;
    if (!out.covariance) continue;
    const double trace = out.covariance->topLeftCorner<3, 3>().trace();
    if (!solved) {
      ASSERT_TRUE(before.covariance.has_value());
      EXPECT_EQ(*before.covariance, *out.covariance);  // bit for bit
      if (previous_trace >= 0.0) {
        ++compared;
        grew += trace > previous_trace ? 1 : 0;
      }
    }
    previous_trace = solved ? -1.0 : trace;
  }
  EXPECT_GT(compared, 400);
  EXPECT_EQ(grew, compared);
}

TEST(PublishedCovariance, OptionOffLeavesItUnknownAndThePosesUnchanged) {
  // The covariance only reads the problem: the same poses to the last bit.
  const CircleRun run(30.0, true);
  EstimatorOptions off = run.options;
  off.pose_covariance = false;
  Estimator a(run.options), b(off);
  for (size_t k = 0; k < run.odometry.size(); ++k) {
    const PoseOutput pa = a.AddOdometry(run.odometry[k]);
    const PoseOutput pb = b.AddOdometry(run.odometry[k]);
    for (const BearingMeasurement& m : run.bearings[k]) {
      a.AddBearing(m);
      b.AddBearing(m);
    }
    ASSERT_EQ(pa.map_T_body.matrix(), pb.map_T_body.matrix()) << k;
    EXPECT_FALSE(pb.covariance.has_value());
  }
}

}  // namespace
}  // namespace viwid::est
