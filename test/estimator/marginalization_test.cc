// Marginalization: fixed-lag equals batch on a linear chain after every
// update; marginalizing at the optimum leaves the kept blocks' means and
// covariances unchanged; the prior's null space is exactly the gauge without
// an anchor and empty with one.
#include <map>
#include <random>

#include <Eigen/Eigenvalues>
#include <ceres/ceres.h>
#include <ceres/normal_prior.h>
#include <gtest/gtest.h>

#include "fixtures.h"
#include "viwid/estimator/factors/bearing_factor.h"
#include "viwid/estimator/factors/marginal_prior_factor.h"
#include "viwid/estimator/factors/odometry_factor.h"
#include "viwid/estimator/factors/pose_prior_factor.h"
#include "viwid/estimator/factors/position_prior_factor.h"
#include "viwid/estimator/marginalization.h"
#include "viwid/estimator/pose.h"

namespace viwid::est {
namespace {

// r = S (x_b − x_a − z): a linear relative measurement in R².
class Relative2 final : public ceres::SizedCostFunction<2, 2, 2> {
 public:
  Relative2(const Eigen::Vector2d& z, double sigma) : z_(z), w_(1.0 / sigma) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    r[0] = w_ * (p[1][0] - p[0][0] - z_.x());
    r[1] = w_ * (p[1][1] - p[0][1] - z_.y());
    if (J != nullptr) {
      if (J[0] != nullptr) { J[0][0] = -w_; J[0][1] = 0; J[0][2] = 0; J[0][3] = -w_; }
      if (J[1] != nullptr) { J[1][0] = w_; J[1][1] = 0; J[1][2] = 0; J[1][3] = w_; }
    }
    return true;
  }
 private:
  Eigen::Vector2d z_;
  double w_;
};

ceres::Solver::Options ExactOptions() {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = 50;
  o.function_tolerance = 1e-20;
  o.gradient_tolerance = 1e-20;
  o.parameter_tolerance = 1e-20;
  // Essentially Gauss-Newton: exact in one step on a linear problem.
  o.initial_trust_region_radius = 1e16;
  o.max_trust_region_radius = 1e16;
  o.logging_type = ceres::SILENT;
  return o;
}

struct LinearFactor {
  std::shared_ptr<ceres::CostFunction> cost;
  std::vector<BlockKey> blocks;
};

TEST(Marginalization, FixedLagEqualsBatchOnALinearChainAfterEveryUpdate) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const int kSteps = 40;
  const size_t kWindow = 5;
  const int kLandmarks = 3;
  std::vector<Eigen::Vector2d> truth_x, truth_l;
  for (int j = 0; j < kLandmarks; ++j) truth_l.emplace_back(5.0 * n(rng), 5.0 * n(rng));
  std::map<BlockKey, std::array<double, 2>> fl_values;  // fixed-lag state
  std::vector<LinearFactor> all;                        // every factor ever (batch)
  std::vector<LinearFactor> window;                     // factors in the fixed-lag window
  MarginalPrior prior;
  std::vector<int64_t> window_poses;
  auto pose_key = [](int i) { return BlockKey{BlockKind::kPose, i}; };
  auto lm_key = [](int j) { return BlockKey{BlockKind::kAp, j}; };
  for (int j = 0; j < kLandmarks; ++j) fl_values[lm_key(j)] = {0.0, 0.0};

  for (int i = 0; i < kSteps; ++i) {
    truth_x.emplace_back(0.5 * i, std::sin(0.3 * i));
    fl_values[pose_key(i)] = {0.0, 0.0};
    window_poses.push_back(i);
    std::vector<LinearFactor> added;
    if (i == 0) {
      ceres::Matrix A = ceres::Matrix::Identity(2, 2) * 10.0;
      ceres::Vector b = truth_x[0] + 0.01 * Eigen::Vector2d(n(rng), n(rng));
      added.push_back({std::make_shared<ceres::NormalPrior>(A, b), {pose_key(0)}});
    } else {
      const Eigen::Vector2d z = truth_x[i] - truth_x[i - 1] + 0.05 * Eigen::Vector2d(n(rng), n(rng));
      added.push_back({std::make_shared<Relative2>(z, 0.05), {pose_key(i - 1), pose_key(i)}});
    }
    for (int j = 0; j < kLandmarks; ++j) {
      if ((i + j) % 2 != 0) continue;
      const Eigen::Vector2d z = truth_l[j] - truth_x[i] + 0.2 * Eigen::Vector2d(n(rng), n(rng));
      added.push_back({std::make_shared<Relative2>(z, 0.2), {pose_key(i), lm_key(j)}});
    }
    all.insert(all.end(), added.begin(), added.end());
    window.insert(window.end(), added.begin(), added.end());

    // Fixed-lag solve: window factors + prior.
    {
      ceres::Problem::Options po;
      po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      ceres::Problem problem(po);
      for (const LinearFactor& f : window) {
        std::vector<double*> ptrs;
        for (const BlockKey& k : f.blocks) ptrs.push_back(fl_values[k].data());
        problem.AddResidualBlock(f.cost.get(), nullptr, ptrs);
      }
      std::unique_ptr<ceres::CostFunction> pf(MarginalPriorFactor::Create(prior));
      if (pf) {
        std::vector<double*> ptrs;
        for (const BlockKey& k : prior.keys) ptrs.push_back(fl_values[k].data());
        problem.AddResidualBlock(pf.get(), nullptr, ptrs);
      }
      ceres::Solver::Summary s;
      ceres::Solve(ExactOptions(), &problem, &s);
      ASSERT_TRUE(s.IsSolutionUsable());
    }
    // Batch solve over everything.
    std::map<BlockKey, std::array<double, 2>> batch;
    {
      ceres::Problem::Options po;
      po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      ceres::Problem problem(po);
      for (const LinearFactor& f : all) {
        std::vector<double*> ptrs;
        for (const BlockKey& k : f.blocks) {
          batch.emplace(k, std::array<double, 2>{0.0, 0.0});
          ptrs.push_back(batch[k].data());
        }
        problem.AddResidualBlock(f.cost.get(), nullptr, ptrs);
      }
      ceres::Solver::Summary s;
      ceres::Solve(ExactOptions(), &problem, &s);
      ASSERT_TRUE(s.IsSolutionUsable());
    }
    for (int64_t p : window_poses) {
      for (int d = 0; d < 2; ++d) {
        EXPECT_NEAR(fl_values[pose_key(p)][d], batch[pose_key(p)][d], 1e-9) << "step " << i << " pose " << p;
      }
    }
    for (int j = 0; j < kLandmarks; ++j) {
      if (!batch.count(lm_key(j))) continue;
      for (int d = 0; d < 2; ++d) EXPECT_NEAR(fl_values[lm_key(j)][d], batch[lm_key(j)][d], 1e-9);
    }

    // Marginalize the oldest pose when the window is full.
    if (window_poses.size() > kWindow) {
      const BlockKey oldest = pose_key(static_cast<int>(window_poses.front()));
      std::vector<LinearizedFactor> lin;
      std::unique_ptr<ceres::CostFunction> pf(MarginalPriorFactor::Create(prior));
      auto ref = [&](const BlockKey& k) {
        return BlockRef{k, BlockType::kEuclidean, 2, fl_values[k].data()};
      };
      if (pf) {
        std::vector<BlockRef> refs;
        for (const BlockKey& k : prior.keys) refs.push_back(ref(k));
        lin.push_back({pf.get(), nullptr, refs});
      }
      std::vector<LinearFactor> remaining;
      for (const LinearFactor& f : window) {
        if (std::find(f.blocks.begin(), f.blocks.end(), oldest) == f.blocks.end()) {
          remaining.push_back(f);
          continue;
        }
        std::vector<BlockRef> refs;
        for (const BlockKey& k : f.blocks) refs.push_back(ref(k));
        lin.push_back({f.cost.get(), nullptr, refs});
      }
      MarginalizationResult res = Marginalize(lin, {oldest});
      ASSERT_TRUE(res.ok);
      EXPECT_EQ(res.dropped_dimensions, 0);
      prior = res.prior;
      window = remaining;
      window_poses.erase(window_poses.begin());
      // The prior spans the next pose and the landmarks only.
      EXPECT_LE(prior.tangent_dim(), 2 + 2 * kLandmarks);
    }
  }
}

// A small SE(3) problem: poses in general 3D attitude, APs, odometry and bearings.
struct SmallProblem {
  std::vector<PoseBlock> poses;
  std::vector<std::array<double, 3>> aps;
  struct F {
    std::shared_ptr<ceres::CostFunction> cost;
    std::vector<BlockKey> blocks;
  };
  std::vector<F> factors;
  std::unique_ptr<ceres::Manifold> manifold = MakePoseManifold();

  double* Values(const BlockKey& k) {
    return k.kind == BlockKind::kPose ? poses[k.id].data() : aps[k.id].data();
  }
  BlockRef Ref(const BlockKey& k) {
    return k.kind == BlockKind::kPose ? BlockRef{k, BlockType::kPose, 7, Values(k)}
                                      : BlockRef{k, BlockType::kEuclidean, 3, Values(k)};
  }

  SmallProblem(int num_poses, int num_aps, bool anchor, bool height_priors, uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<Eigen::Isometry3d> truth;
    for (int i = 0; i < num_poses; ++i) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = (Eigen::AngleAxisd(0.4 * i + 0.1 * n(rng), Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(0.3 * n(rng), Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(0.3 * n(rng), Eigen::Vector3d::UnitY()))
                       .toRotationMatrix();
      T.translation() = Eigen::Vector3d(1.0 * i, 0.5 * n(rng), 0.3 * n(rng));
      truth.push_back(T);
      poses.push_back(ToPoseBlock(T));
    }
    for (int j = 0; j < num_aps; ++j) {
      aps.push_back({3.0 * n(rng) + 2.0, 4.0 + 2.0 * j, 2.5 + 0.5 * n(rng)});
    }
    if (anchor) {
      factors.push_back({std::shared_ptr<ceres::CostFunction>(
                             PosePriorFactor::Create(truth[0], Matrix6d::Identity() * 100.0)),
                         {{BlockKind::kPose, 0}}});
    }
    for (int i = 1; i < num_poses; ++i) {
      Eigen::Isometry3d d = truth[i - 1].inverse() * truth[i];
      d.translation() += 0.02 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      factors.push_back({std::shared_ptr<ceres::CostFunction>(
                             OdometryFactor::Create(d, Matrix6d::Identity() * 20.0)),
                         {{BlockKind::kPose, i - 1}, {BlockKind::kPose, i}}});
    }
    for (int i = 0; i < num_poses; ++i) {
      for (int j = 0; j < num_aps; ++j) {
        BearingConstants c;
        c.k_T_array = Eigen::Isometry3d::Identity();
        c.sigma_rad = 0.05;
        c.azimuth_rad = WrapAngle(
            PredictBearing(truth[i], Eigen::Vector3d(aps[j][0], aps[j][1], aps[j][2])) + 0.05 * n(rng));
        factors.push_back({std::shared_ptr<ceres::CostFunction>(BearingFactor::Create(c)),
                           {{BlockKind::kPose, i}, {BlockKind::kAp, j}}});
      }
    }
    if (height_priors) {
      for (int j = 0; j < num_aps; ++j) {
        Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
        S(2, 2) = 1.0;
        factors.push_back({std::shared_ptr<ceres::CostFunction>(
                               PositionPriorFactor::Create(Eigen::Vector3d(0, 0, 2.5), S)),
                           {{BlockKind::kAp, j}}});
      }
    }
    // Perturb the starting point.
    for (auto& p : poses) {
      for (int k = 0; k < 3; ++k) p[k] += 0.1 * n(rng);
    }
    for (auto& a : aps) {
      for (int k = 0; k < 2; ++k) a[k] += 0.3 * n(rng);
    }
  }

  void AddTo(ceres::Problem* problem, const std::vector<F>& fs) {
    for (const F& f : fs) {
      std::vector<double*> ptrs;
      for (const BlockKey& k : f.blocks) {
        ptrs.push_back(Values(k));
        if (k.kind == BlockKind::kPose) problem->AddParameterBlock(Values(k), 7, manifold.get());
      }
      problem->AddResidualBlock(f.cost.get(), nullptr, ptrs);
    }
  }
};

ceres::Problem::Options NotOwning() {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return po;
}

TEST(Marginalization, AtTheOptimumMeansAndCovariancesAreUnchanged) {
  SmallProblem sp(6, 3, /*anchor=*/true, /*height_priors=*/true, 11);
  ceres::Problem full(NotOwning());
  sp.AddTo(&full, sp.factors);
  ceres::Solver::Summary s;
  ceres::Solve(ExactOptions(), &full, &s);
  ASSERT_TRUE(s.IsSolutionUsable());

  auto covariances = [&](ceres::Problem* problem, std::vector<Eigen::MatrixXd>* out) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance cov(co);
    std::vector<const double*> blocks;
    for (int i = 1; i < 6; ++i) blocks.push_back(sp.poses[i].data());
    for (int j = 0; j < 3; ++j) blocks.push_back(sp.aps[j].data());
    ASSERT_TRUE(cov.Compute(blocks, problem));
    for (const double* b : blocks) {
      const int n = b == sp.aps[0].data() || b == sp.aps[1].data() || b == sp.aps[2].data() ? 3 : 6;
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(n, n);
      ASSERT_TRUE(cov.GetCovarianceBlockInTangentSpace(b, b, c.data()));
      out->push_back(c);
    }
  };
  std::vector<Eigen::MatrixXd> cov_full;
  covariances(&full, &cov_full);
  std::vector<PoseBlock> poses_opt = sp.poses;
  std::vector<std::array<double, 3>> aps_opt = sp.aps;

  // Marginalize pose 0 at the optimum.
  const BlockKey k0{BlockKind::kPose, 0};
  std::vector<LinearizedFactor> lin;
  std::vector<SmallProblem::F> rest;
  for (const auto& f : sp.factors) {
    if (std::find(f.blocks.begin(), f.blocks.end(), k0) == f.blocks.end()) {
      rest.push_back(f);
      continue;
    }
    std::vector<BlockRef> refs;
    for (const BlockKey& k : f.blocks) refs.push_back(sp.Ref(k));
    lin.push_back({f.cost.get(), nullptr, refs});
  }
  MarginalizationResult res = Marginalize(lin, {k0});
  ASSERT_TRUE(res.ok);
  std::shared_ptr<ceres::CostFunction> prior(MarginalPriorFactor::Create(res.prior));
  ASSERT_TRUE(prior);
  std::vector<BlockKey> pk = res.prior.keys;
  rest.push_back({prior, pk});
  ceres::Problem reduced(NotOwning());
  sp.AddTo(&reduced, rest);
  ceres::Solve(ExactOptions(), &reduced, &s);
  ASSERT_TRUE(s.IsSolutionUsable());
  for (int i = 1; i < 6; ++i) {
    EXPECT_LT(PoseMinus(sp.poses[i].data(), poses_opt[i].data()).norm(), 1e-7) << "pose " << i;
  }
  for (int j = 0; j < 3; ++j) {
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(sp.aps[j][d], aps_opt[j][d], 1e-7);
  }
  std::vector<Eigen::MatrixXd> cov_reduced;
  covariances(&reduced, &cov_reduced);
  ASSERT_EQ(cov_full.size(), cov_reduced.size());
  for (size_t b = 0; b < cov_full.size(); ++b) {
    EXPECT_LT((cov_full[b] - cov_reduced[b]).norm(), 1e-6 * cov_full[b].norm()) << "block " << b;
  }
}

// The 6 generators of a global rigid motion in the prior's tangent coordinates:
// translation v and rotation ω act as δt = ω×t + v, δφ = ω/2 (left, half
// angle) on poses and δx = ω×x + v on APs.
Eigen::MatrixXd GaugeDirections(const MarginalPrior& p) {
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(p.tangent_dim(), 6);
  for (size_t i = 0; i < p.keys.size(); ++i) {
    const int off = p.TangentOffset(i);
    const Eigen::Vector3d t(p.linearization_point[i][0], p.linearization_point[i][1],
                            p.linearization_point[i][2]);
    for (int g = 0; g < 6; ++g) {
      Eigen::Vector3d v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
      (g < 3 ? v : w)[g % 3] = 1.0;
      G.block<3, 1>(off, g) = w.cross(t) + v;
      if (p.types[i] == BlockType::kPose) G.block<3, 1>(off + 3, g) = 0.5 * w;
    }
  }
  return G;
}

TEST(Marginalization, PriorHasExactlyTheGaugeNullSpaceWithoutAnchorAndFullRankWithIt) {
  for (bool anchor : {false, true}) {
    SmallProblem sp(5, 3, anchor, /*height_priors=*/false, 5);
    // Marginalize pose 0 out of every factor of the problem.
    std::vector<LinearizedFactor> lin;
    for (const auto& f : sp.factors) {
      std::vector<BlockRef> refs;
      for (const BlockKey& k : f.blocks) refs.push_back(sp.Ref(k));
      lin.push_back({f.cost.get(), nullptr, refs});
    }
    MarginalizationResult res = Marginalize(lin, {BlockKey{BlockKind::kPose, 0}});
    ASSERT_TRUE(res.ok);
    const int n = res.prior.tangent_dim();
    EXPECT_EQ(n, 4 * 6 + 3 * 3);
    if (!anchor) {
      EXPECT_EQ(res.dropped_dimensions, 6);
      EXPECT_EQ(res.prior.A.rows(), n - 6);
      const Eigen::MatrixXd G = GaugeDirections(res.prior);
      // The gauge directions carry no information...
      EXPECT_LT((res.prior.A * G).norm(), 1e-6 * res.prior.A.norm());
      // ...and they are 6 independent directions.
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(G);
      EXPECT_GT(svd.singularValues()[5], 0.1);
    } else {
      EXPECT_EQ(res.dropped_dimensions, 0);
      EXPECT_EQ(res.prior.A.rows(), n);
    }
  }
}

// First-estimate Jacobians (BlockRef::linearization): the factors are
// linearized at the given points, not at the current values; the prior's x̄
// is that point, its null space the gauge there, and the current residual is
// carried to it — for linear factors exactly the prior linearized there.
TEST(Marginalization, FirstEstimateJacobiansLinearizeAtTheGivenPointWithTheCurrentResidual) {
  {
    // Linear chain x0 - x1 - x2 with a prior on x0: carrying the residual is exact.
    std::vector<std::array<double, 2>> cur = {{{0.3, -0.2}}, {{1.4, 0.1}}, {{2.2, 0.5}}};
    std::vector<std::array<double, 2>> lin = {{{0.0, 0.0}}, {{1.0, 0.0}}, {{2.0, 0.0}}};
    Relative2 f01(Eigen::Vector2d(1.1, 0.05), 0.1), f12(Eigen::Vector2d(0.9, -0.1), 0.2);
    ceres::NormalPrior p0(Eigen::Matrix2d::Identity() * 3.0, Eigen::Vector2d(0.1, 0.2));
    auto refs = [&](std::vector<std::array<double, 2>>& values, bool fej) {
      std::vector<BlockRef> r;
      for (int i = 0; i < 3; ++i) {
        r.push_back({{BlockKind::kAp, i},
                     BlockType::kEuclidean,
                     2,
                     values[i].data(),
                     fej ? lin[i].data() : nullptr});
      }
      return r;
    };
    auto marginalize = [&](std::vector<std::array<double, 2>>& values, bool fej) {
      const std::vector<BlockRef> r = refs(values, fej);
      return Marginalize(
          {{&p0, nullptr, {r[0]}}, {&f01, nullptr, {r[0], r[1]}}, {&f12, nullptr, {r[1], r[2]}}},
          {BlockKey{BlockKind::kAp, 0}});
    };
    MarginalizationResult fej = marginalize(cur, true);
    MarginalizationResult at_lin = marginalize(lin, false);
    ASSERT_TRUE(fej.ok && at_lin.ok);
    EXPECT_LT((fej.prior.A - at_lin.prior.A).norm(), 1e-12);
    EXPECT_LT((fej.prior.r0 - at_lin.prior.r0).norm(), 1e-12);
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(fej.prior.linearization_point[i][0], lin[i + 1][0]);
      EXPECT_EQ(fej.prior.linearization_point[i][1], lin[i + 1][1]);
    }
  }
  {
    // Poses and bearings without an anchor: the Jacobians are those at the
    // first estimates, so the null space is the gauge at those points even
    // though the current values moved.
    SmallProblem sp(5, 3, /*anchor=*/false, /*height_priors=*/false, 5);
    const std::vector<PoseBlock> first_poses = sp.poses;
    const std::vector<std::array<double, 3>> first_aps = sp.aps;
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0.0, 1.0);
    for (auto& p : sp.poses) {
      for (int k = 0; k < 3; ++k) p[k] += 0.2 * n(rng);
      Eigen::Map<Eigen::Quaterniond> q(p.data() + 3);
      q = (Eigen::AngleAxisd(0.1 * n(rng), Eigen::Vector3d::UnitZ()) * q).normalized();
    }
    for (auto& a : sp.aps) {
      for (int k = 0; k < 2; ++k) a[k] += 0.3 * n(rng);
    }
    auto first = [&](const BlockKey& k) -> const double* {
      return k.kind == BlockKind::kPose ? first_poses[k.id].data() : first_aps[k.id].data();
    };
    std::vector<LinearizedFactor> lin;
    for (const auto& f : sp.factors) {
      std::vector<BlockRef> refs;
      for (const BlockKey& k : f.blocks) {
        refs.push_back(sp.Ref(k));
        refs.back().linearization = first(k);
      }
      lin.push_back({f.cost.get(), nullptr, refs});
    }
    MarginalizationResult res = Marginalize(lin, {BlockKey{BlockKind::kPose, 0}});
    ASSERT_TRUE(res.ok);
    EXPECT_EQ(res.dropped_dimensions, 6);
    for (size_t i = 0; i < res.prior.keys.size(); ++i) {
      const double* x = first(res.prior.keys[i]);
      for (int d = 0; d < res.prior.ambient[i]; ++d)
        EXPECT_EQ(res.prior.linearization_point[i][d], x[d]);
    }
    const Eigen::MatrixXd G = GaugeDirections(res.prior);
    EXPECT_LT((res.prior.A * G).norm(), 1e-6 * res.prior.A.norm());
    // ...which is not what linearizing at the current values gives.
    std::vector<LinearizedFactor> plain;
    for (const auto& f : sp.factors) {
      std::vector<BlockRef> refs;
      for (const BlockKey& k : f.blocks) refs.push_back(sp.Ref(k));
      plain.push_back({f.cost.get(), nullptr, refs});
    }
    MarginalizationResult now = Marginalize(plain, {BlockKey{BlockKind::kPose, 0}});
    ASSERT_TRUE(now.ok);
    EXPECT_GT(
        (now.prior.A.transpose() * now.prior.A - res.prior.A.transpose() * res.prior.A).norm(),
        1e-3 * (res.prior.A.transpose() * res.prior.A).norm());
  }
}

}  // namespace
}  // namespace viwid::est
