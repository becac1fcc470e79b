// RSSI: spatially correlated shadowing, the −65 dBm filter keeps near/LOS and
// drops far/NLOS APs, and the smoothed-RSSI peak lies 0.5–4.4 m from the AP
// (DESIGN §6 item 1), typically.
#include "viwid/sim/rssi_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "viwid/sim/scenario.h"
#include "viwid/sim/stats.h"

namespace viwid::sim {
namespace {

TEST(RssiModelTest, ShadowingHasItsSigmaAndCorrelationLength) {
  const ShadowingField f(4.0, 2.0, 3);
  double s2 = 0, near = 0, far = 0;
  int n = 0;
  for (double x = 0; x < 200; x += 1.3) {
    for (double y = 0; y < 200; y += 1.3) {
      const double v = f.At({x, y});
      s2 += v * v;
      near += v * f.At({x + 0.3, y});
      far += v * f.At({x + 10.0, y});
      ++n;
    }
  }
  EXPECT_NEAR(std::sqrt(s2 / n), 4.0, 0.8);
  // Covariance exp(−d²/2ℓ²): 0.99 at 0.3 m, ~0 at 10 m.
  EXPECT_GT(near / s2, 0.9);
  EXPECT_LT(std::abs(far / s2), 0.15);
}

TEST(RssiModelTest, MeanFallsWithDistanceAndWalls) {
  const RssiSpec spec;
  EXPECT_NEAR(MeanRssiDbm(spec, 1.0, 0, false, 8.0), spec.p0_dbm, 1e-12);
  EXPECT_NEAR(MeanRssiDbm(spec, 10.0, 0, false, 8.0), spec.p0_dbm - 10 * spec.path_loss_exponent,
              1e-12);
  EXPECT_NEAR(MeanRssiDbm(spec, 10.0, 2, true, 8.0) - MeanRssiDbm(spec, 10.0, 0, false, 8.0),
              -2 * spec.wall_loss_db - 8.0, 1e-12);
}

TEST(RssiModelTest, FilterKeepsNearLosDropsFarNlos) {
  ScenarioConfig c = OfficeScenario(OdometryKind::kPerfect, 600.0, 4);
  const double threshold = c.rssi.min_report_dbm;
  c.rssi.min_report_dbm = -1e9;  // see every scheduled update
  const SimulatedRun run = Simulate(c);
  int near_kept = 0, near_n = 0, far_kept = 0, far_n = 0;
  for (const SimulatedBearing& b : run.bearings) {
    const Eigen::Vector3d p = (run.trajectory.PoseAt(b.t_ns) * run.body_T_array).translation();
    const double d = (run.aps[static_cast<size_t>(b.ap_index)].position - p).norm();
    if (d < 8.0 && b.walls_crossed == 0) {
      ++near_n;
      near_kept += b.rssi_dbm >= threshold;
    } else if (d > 12.0 && b.walls_crossed >= 2) {
      ++far_n;
      far_kept += b.rssi_dbm >= threshold;
    }
  }
  ASSERT_GT(near_n, 1000);
  ASSERT_GT(far_n, 1000);
  EXPECT_GT(static_cast<double>(near_kept) / near_n, 0.97);
  EXPECT_LT(static_cast<double>(far_kept) / far_n, 0.1);
}

TEST(RssiModelTest, PeakDistanceDistribution) {
  std::vector<double> d;
  for (uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    const SimulatedRun run = Simulate(OfficeScenario(OdometryKind::kPerfect, 1380.0, seed));
    const RssiPeakStats s = ComputeRssiPeakStats(run);
    for (double v : s.global_xy_m) {
      ASSERT_TRUE(std::isfinite(v));  // every AP is heard
      d.push_back(v);
    }
  }
  // DESIGN §6: 0.5–4.4 m on real data. Here: median 1–3 m, 80% under 4.5 m,
  // and not all at the AP (the peak is displaced by shadowing).
  EXPECT_GE(Percentile(d, 50), 1.0);
  EXPECT_LE(Percentile(d, 50), 3.0);
  EXPECT_LE(Percentile(d, 80), 4.5);
  EXPECT_GE(Percentile(d, 90), 2.5);
}

}  // namespace
}  // namespace viwid::sim
