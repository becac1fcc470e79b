// PoseOutput::covariance on simulated office runs (the project's scenario
// simulator): WiFi information shows in it, and how consistent it is.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim_runner.h"
#include "viwid/estimator/pose_covariance.h"

namespace viwid::est {
namespace {

struct Consistency {
  std::vector<double> sigma_xy_m;  // √trace of the XY block, per sample
  std::vector<double> nees_xy;     // eᵀ Σ⁻¹ e, 2 degrees of freedom
  std::vector<double> nees_yaw;    // (yaw error / σ_rot_z)², 1 degree of freedom
  std::vector<double> t_s;
};

Consistency RunConsistency(const sim::SimulatedRun& run) {
  Estimator est(testing::OptionsFor(run));
  Consistency c;
  testing::Feed(run, &est, [&](size_t k, const PoseOutput& p, double) {
    if (!p.covariance) return;
    const Eigen::Isometry3d& truth = run.truth[k].world_T_body;
    const Eigen::Matrix2d S = WorldXyCovariance(p.map_T_body, *p.covariance);
    const Eigen::Vector2d e = (p.map_T_body.translation() - truth.translation()).head<2>();
    const Eigen::Matrix3d dR = truth.linear().transpose() * p.map_T_body.linear();
    const double yaw_error = std::atan2(dR(1, 0), dR(0, 0));
    c.t_s.push_back(1e-9 * static_cast<double>(run.truth[k].t_ns - run.truth.front().t_ns));
    c.sigma_xy_m.push_back(std::sqrt(S.trace()));
    c.nees_xy.push_back(e.dot(S.ldlt().solve(e)));
    c.nees_yaw.push_back(yaw_error * yaw_error / (*p.covariance)(5, 5));
  });
  return c;
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

double ShareBelow(const std::vector<double>& v, double bound) {
  return v.empty() ? 0.0
                   : static_cast<double>(std::count_if(v.begin(), v.end(),
                                                       [&](double x) { return x <= bound; })) /
                         static_cast<double>(v.size());
}

// Mean over the samples at or after t0.
double MeanAfter(const Consistency& c, const std::vector<double>& v, double t0) {
  std::vector<double> late;
  for (size_t i = 0; i < v.size(); ++i)
    if (c.t_s[i] >= t0) late.push_back(v[i]);
  return Mean(late);
}

TEST(PoseCovarianceSim, WifiMakesTheLatePositionSigmaSmallerThanOdometryAlone) {
  sim::ScenarioConfig sc = sim::OfficeScenario(sim::OdometryKind::kVioLike, 240.0, 1);
  sc.SetArray(sim::ArrayKind::kSquare);
  const sim::SimulatedRun wifi = sim::Simulate(sc);
  sim::SimulatedRun odometry_only = wifi;
  odometry_only.bearings.clear();
  const Consistency a = RunConsistency(wifi);
  const Consistency b = RunConsistency(odometry_only);
  ASSERT_FALSE(a.sigma_xy_m.empty());
  ASSERT_FALSE(b.sigma_xy_m.empty());
  const double late_a = MeanAfter(a, a.sigma_xy_m, 180.0);
  const double late_b = MeanAfter(b, b.sigma_xy_m, 180.0);
  std::printf("late (180-240 s) XY sigma: with WiFi %.3f m, odometry only %.3f m\n", late_a, late_b);
  EXPECT_LT(late_a, late_b);
}

TEST(PoseCovarianceSim, ReportsTheNeesOfTheXyPositionOverAVioRun) {
  // A consistency figure, not a tuning target: for a consistent estimator
  // the XY NEES averages 2 (95% below 5.99) and the yaw NEES 1 (95% below
  // 3.84). Measured (docs/estimator.md): median XY NEES 1.1–8.1 over the
  // full-length runs of seeds 1–4, VIO and wheel — consistent on some,
  // overconfident by up to ~4× in variance on others. The bound (median within 20× of 2 either
  // way) catches only a covariance off by an order of magnitude or more
  // (variances published as σ, a unit slip); the conventions themselves are
  // pinned by pose_covariance_test.cc.
  sim::ScenarioConfig sc = sim::OfficeScenario(sim::OdometryKind::kVioLike, 300.0, 1);
  sc.SetArray(sim::ArrayKind::kSquare);
  const Consistency c = RunConsistency(sim::Simulate(sc));
  ASSERT_GT(c.nees_xy.size(), 5000u);
  std::vector<double> sorted = c.nees_xy;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::printf(
      "XY NEES over %zu samples: mean %.2f, median %.2f, share <= 5.99: %.2f; yaw NEES mean "
      "%.2f, share <= 3.84: %.2f; median XY sigma %.3f m\n",
      c.nees_xy.size(), Mean(c.nees_xy), median, ShareBelow(c.nees_xy, 5.99), Mean(c.nees_yaw),
      ShareBelow(c.nees_yaw, 3.84), testing::Percentile(c.sigma_xy_m, 0.5));
  EXPECT_GT(median, 2.0 / 20.0);
  EXPECT_LT(median, 2.0 * 20.0);
}

}  // namespace
}  // namespace viwid::est
