// Nonlinear runs on the project's scenario simulator: fixed-lag vs batch,
// AP convergence, DESIGN §6 outliers, linear arrays with mirrored bearings.
#include <map>

#include <gtest/gtest.h>

#include "sim_runner.h"
#include "viwid/estimator/smoother.h"

namespace viwid::est {
namespace {

using testing::RunResult;
using testing::RunScenario;

// Benign bearings (Gaussian core, no bias, no bad stretches): the smoother's
// nonlinear machinery against the batch optimum without the robust parts
// dominating.
sim::ScenarioConfig CleanOffice(double duration_s, uint64_t seed) {
  sim::ScenarioConfig c = sim::OfficeScenario(sim::OdometryKind::kVioLike, duration_s, seed);
  c.bearing.bias_min_rad = c.bearing.bias_max_rad = 0.0;
  c.bearing.core_sigma_rad = 3.0 * M_PI / 180.0;
  c.bearing.core_rho = 0.0;
  c.bearing.good_mean_s = 1e9;  // never a bad stretch
  c.nlos.rate_per_min = 0.0;
  return c;
}

TEST(Nonlinear, FixedLagStaysWithinTenPercentOfBatchAndApsConverge) {
  const sim::SimulatedRun run = sim::Simulate(CleanOffice(420.0, 3));
  EstimatorOptions o = testing::OptionsFor(run);
  o.bearing_sigma_rad = 0.06;
  EstimatorTuning tu;
  tu.log_marginalized_poses = true;
  const RunResult fl = RunScenario(run, o, tu);
  o.batch = true;
  const RunResult batch = RunScenario(run, o, EstimatorTuning(), 50);
  std::printf("fixed-lag median %.3f m p90 %.3f | batch median %.3f p90 %.3f | online %.3f | odometry %.3f\n",
              fl.fixed_lag.median_xy_m, fl.fixed_lag.p90_xy_m, batch.keyframes.median_xy_m,
              batch.keyframes.p90_xy_m, fl.online.median_xy_m, fl.odometry.median_xy_m);
  EXPECT_LE(fl.fixed_lag.median_xy_m, 1.10 * batch.keyframes.median_xy_m);
  EXPECT_LT(fl.fixed_lag.median_xy_m, fl.odometry.median_xy_m);
  ASSERT_EQ(fl.aps_initialized, 4);
  for (double e : fl.ap_errors_m) EXPECT_LT(e, 1.0);
  EXPECT_EQ(fl.stats.solve_failures, 0u);
}

TEST(Nonlinear, DesignSixOutliersStayBoundedAndNeverEnterThePriorAtFullWeight) {
  // DESIGN §6 statistics: heavy tails, correlated bad stretches, per-AP bias.
  sim::ScenarioConfig c = sim::OfficeScenario(sim::OdometryKind::kVioLike, 420.0, 2);
  const sim::SimulatedRun run = sim::Simulate(c);
  EstimatorOptions o = testing::OptionsFor(run);
  EstimatorTuning tu;
  tu.log_marginalized_bearings = true;
  Estimator est(o, tu);
  std::map<std::pair<int64_t, std::string>, const sim::SimulatedBearing*> by_key;
  for (const sim::SimulatedBearing& b : run.bearings) by_key[{b.t_ns, b.ap_id}] = &b;
  size_t bi = 0;
  double max_err = 0.0, max_odo = 0.0;
  for (size_t k = 0; k < run.odometry.size(); ++k) {
    const sim::OdometrySample& s = run.odometry[k];
    while (bi < run.bearings.size() && run.bearings[bi].t_ns <= s.t_ns) {
      const sim::SimulatedBearing& sb = run.bearings[bi++];
      BearingMeasurement b;
      b.t_ns = sb.t_ns;
      b.ap_id = sb.ap_id;
      b.azimuth_rad = sb.azimuth_rad;
      b.rssi_dbm = sb.rssi_dbm;
      est.AddBearing(b);
    }
    OdometrySample os;
    os.t_ns = s.t_ns;
    os.odom_T_body = s.odom_T_body;
    os.increment_covariance = s.increment_covariance;
    const PoseOutput p = est.AddOdometry(os);
    const Eigen::Vector3d truth = run.truth[k].world_T_body.translation();
    max_err = std::max(max_err, (p.map_T_body.translation() - truth).head<2>().norm());
    max_odo = std::max(max_odo, (s.odom_T_body.translation() - truth).head<2>().norm());
  }
  std::printf("max online error %.2f m, odometry %.2f m\n", max_err, max_odo);
  EXPECT_LT(max_err, 2.0);
  EXPECT_EQ(est.Stats().solve_failures, 0u);
  // Every bearing that entered the prior: gross outliers (true error beyond
  // 45° after the AP's bias) must be out or down-weighted.
  int entered = 0, gross_entered = 0, gross_marginalized = 0;
  for (const MarginalizedBearing& m : est.smoother().marginalized_bearings()) {
    auto it = by_key.find({m.t_ns, m.ap_id});
    ASSERT_NE(it, by_key.end());
    const sim::SimulatedBearing& sb = *it->second;
    double bias = 0.0;
    for (const sim::SimulatedAp& a : run.aps) {
      if (a.id == sb.ap_id) bias = a.bias_rad;
    }
    const bool gross = std::abs(WrapAngle(sb.error_rad - bias)) > 45.0 * M_PI / 180.0;
    gross_marginalized += gross && !m.fixed_ray ? 1 : 0;
    if (m.weight <= 0.0) continue;
    ++entered;
    if (gross) {
      ++gross_entered;
      EXPECT_LT(m.weight, 0.5) << "gross outlier at t=" << m.t_ns << " entered with weight " << m.weight;
    }
  }
  std::printf("bearings into the prior %d; gross outliers marginalized %d, of which entered %d\n", entered,
              gross_marginalized, gross_entered);
  EXPECT_GT(entered, 100);
}

TEST(Nonlinear, LinearArrayWithMirroredBearingsIsWithinHalfOfTheSquareArray) {
  sim::ScenarioConfig c = sim::OfficeScenario(sim::OdometryKind::kVioLike, 600.0, 1);
  const sim::SimulatedRun square = sim::Simulate(c);
  c.SetArray(sim::ArrayKind::kLinear);
  const sim::SimulatedRun linear = sim::Simulate(c);
  int mirrored = 0;
  for (const sim::SimulatedBearing& b : linear.bearings) mirrored += b.mirrored ? 1 : 0;
  ASSERT_GT(mirrored, 0);
  const RunResult rs = RunScenario(square, testing::OptionsFor(square), EstimatorTuning());
  const RunResult rl = RunScenario(linear, testing::OptionsFor(linear), EstimatorTuning());
  std::printf("online median: square %.3f m, linear %.3f m (odometry %.3f m); %d mirrored reports\n",
              rs.online.median_xy_m, rl.online.median_xy_m, rs.odometry.median_xy_m, mirrored);
  EXPECT_LE(rl.online.median_xy_m, 1.5 * rs.online.median_xy_m);
  EXPECT_LE(rl.online.p90_xy_m, 1.5 * rs.online.p90_xy_m);
}

}  // namespace
}  // namespace viwid::est
