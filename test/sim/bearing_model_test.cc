// Bearing errors reproduce DESIGN §6 on the office preset: the distribution,
// its time structure (lag-1 correlation, bad stretches), per-AP bias and
// update rate; linear arrays degrade near end-fire and one AP mirrors.
#include "viwid/sim/bearing_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "viwid/sim/scenario.h"
#include "viwid/sim/stats.h"

namespace viwid::sim {
namespace {

// Bearings of several 23-minute office runs, APs renumbered.
std::vector<SimulatedBearing> Pooled(ArrayKind array, std::vector<uint64_t> seeds, int* num_aps) {
  std::vector<SimulatedBearing> all;
  *num_aps = 0;
  for (uint64_t seed : seeds) {
    ScenarioConfig c = OfficeScenario(OdometryKind::kPerfect, 1380.0, seed);
    c.SetArray(array);
    const SimulatedRun run = Simulate(c);
    for (SimulatedBearing b : run.bearings) {
      b.ap_index += *num_aps;
      all.push_back(std::move(b));
    }
    *num_aps += static_cast<int>(run.aps.size());
  }
  return all;
}

TEST(BearingModelTest, EachOfficeRunMatchesMedianAndP90Within10Percent) {
  for (uint64_t seed : {1, 2, 3}) {
    ScenarioConfig c = OfficeScenario(OdometryKind::kPerfect, 1380.0, seed);
    const SimulatedRun run = Simulate(c);
    const BearingErrorStats s = ComputeBearingStats(run.bearings, static_cast<int>(run.aps.size()));
    // DESIGN §6: median 7–8°, 90th 32–42°; 10% beyond either end.
    EXPECT_GE(s.median_deg, 0.9 * 7.0) << "seed " << seed;
    EXPECT_LE(s.median_deg, 1.1 * 8.0) << "seed " << seed;
    EXPECT_GE(s.p90_deg, 0.9 * 32.0) << "seed " << seed;
    EXPECT_LE(s.p90_deg, 1.1 * 42.0) << "seed " << seed;
  }
}

TEST(BearingModelTest, PooledOfficeStatisticsInDesignRanges) {
  int num_aps = 0;
  const auto bearings = Pooled(ArrayKind::kSquare, {21, 22, 23}, &num_aps);
  const BearingErrorStats s = ComputeBearingStats(bearings, num_aps);
  ASSERT_GT(s.count, 60000u);
  EXPECT_GE(s.median_deg, 7.0);
  EXPECT_LE(s.median_deg, 8.0);
  EXPECT_GE(s.p80_deg, 14.0);
  EXPECT_LE(s.p80_deg, 19.0);
  EXPECT_GE(s.p90_deg, 32.0);
  EXPECT_LE(s.p90_deg, 42.0);
  EXPECT_GE(s.p99_deg, 105.0);
  EXPECT_LE(s.p99_deg, 143.0);
  EXPECT_GE(s.frac_over_20, 0.16);
  EXPECT_LE(s.frac_over_20, 0.20);
  EXPECT_GE(s.frac_over_45, 0.06);
  EXPECT_LE(s.frac_over_45, 0.085);
  EXPECT_GE(s.lag1_correlation, 0.82);
  EXPECT_LE(s.lag1_correlation, 0.92);
  // Bad stretches: ~0.5 s median, the longest several seconds, none much over 12 s.
  EXPECT_GT(s.bad_median_s, 0.35);
  EXPECT_LT(s.bad_median_s, 0.7);
  EXPECT_GT(s.bad_max_s, 6.0);
  EXPECT_LT(s.bad_max_s,
            17.0);  // two stretches may merge when the update between them was filtered
  for (int a = 0; a < num_aps; ++a) {
    EXPECT_GE(std::abs(s.bias_deg_per_ap[static_cast<size_t>(a)]), 1.5) << "AP " << a;
    EXPECT_LE(std::abs(s.bias_deg_per_ap[static_cast<size_t>(a)]), 8.5) << "AP " << a;
    EXPECT_GE(s.rate_hz_per_ap[static_cast<size_t>(a)], 10.0) << "AP " << a;
    EXPECT_LE(s.rate_hz_per_ap[static_cast<size_t>(a)], 15.0) << "AP " << a;
  }
}

TEST(BearingModelTest, LinearArrayDegradesNearEndFireAndOneApMirrors) {
  ScenarioConfig c = OfficeScenario(OdometryKind::kPerfect, 1380.0, 5);
  c.SetArray(ArrayKind::kLinear);
  const SimulatedRun run = Simulate(c);
  const BearingErrorStats s = ComputeBearingStats(run.bearings, static_cast<int>(run.aps.size()));
  ASSERT_GT(s.count_beyond_75, 500u);
  EXPECT_GT(s.frac_over_45_beyond_75, 0.5);  // DESIGN §6: more than half beyond 75°
  // Away from end-fire it behaves like the square array.
  EXPECT_GE(s.within_60_median_deg, 6.0);
  EXPECT_LE(s.within_60_median_deg, 9.0);
  int prone = 0;
  for (const SimulatedAp& ap : run.aps) prone += ap.mirror_prone;
  EXPECT_EQ(prone, 1);
  size_t mirrored = 0;
  for (const SimulatedBearing& b : run.bearings) {
    ASSERT_TRUE(b.front_back_ambiguous);
    const double folded = std::abs(FoldFront(b.true_azimuth_rad));
    if (b.mirrored) {
      ++mirrored;
      ASSERT_GT(folded, 60.0 * M_PI / 180.0);
      ASSERT_TRUE(run.aps[static_cast<size_t>(b.ap_index)].mirror_prone);
      ASSERT_GE(std::abs(b.azimuth_rad), M_PI / 2);  // the back branch
    } else {
      ASSERT_LE(std::abs(b.azimuth_rad), M_PI / 2 + 1e-12);  // the front branch
    }
    // Either branch is the report; the error is against the reference: the
    // folded truth compressed by the elevation (the cone angle).
    ASSERT_LE(std::abs(b.reference_rad), folded + 1e-12);
    ASSERT_NEAR(WrapAngle(b.azimuth_rad - b.reference_rad - b.error_rad), 0.0, 1e-9);
  }
  EXPECT_GT(mirrored, 100u);
}

TEST(BearingModelTest, ProcessIsCorrelatedAndHasBias) {
  // The bare process on a static geometry: bias + AR(1) core in good
  // stretches, so the lag-1 correlation of a bad-free run is ρ.
  BearingErrorSpec spec = BearingErrorSpec::ForArray(ArrayKind::kSquare);
  spec.good_mean_s = 1e12;  // never bad
  BearingErrorProcess p(spec, ArrayKind::kSquare, 0.1, false, 42);
  std::vector<double> e;
  auto no_walls = [] { return std::vector<std::pair<int, double>>{}; };
  for (int k = 0; k < 20000; ++k) {
    EXPECT_EQ(p.Advance(k / 12.0, 1.0, no_walls), -1);
    e.push_back(p.Emit(0.5, 0.5, std::nan("")).error);
  }
  double mean = 0;
  for (double v : e) mean += v;
  mean /= e.size();
  double c0 = 0, c1 = 0;
  for (size_t k = 0; k < e.size(); ++k) {
    c0 += (e[k] - mean) * (e[k] - mean);
    if (k > 0) c1 += (e[k] - mean) * (e[k - 1] - mean);
  }
  EXPECT_NEAR(mean, 0.1, 0.02);
  EXPECT_NEAR(c1 / c0, spec.core_rho, 0.02);
  EXPECT_NEAR(std::sqrt(c0 / e.size()), spec.core_sigma_rad, 0.2 * spec.core_sigma_rad);
}

TEST(BearingModelTest, ReflectionStretchFollowsTheWall) {
  BearingErrorSpec spec = BearingErrorSpec::ForArray(ArrayKind::kSquare);
  spec.good_mean_s = 1e-6;  // bad right away
  spec.bad_median_s = 1000.0;
  spec.bad_log_sigma = 0.0;
  spec.bad_max_s = 1000.0;
  spec.reflection_fraction = 1.0;
  spec.bad_drift_rad_per_sqrt_s = 0.0;
  spec.bad_noise_rad = 0.0;
  spec.core_sigma_rad = 0.0;
  BearingErrorProcess p(spec, ArrayKind::kSquare, 0.0, false, 7);
  const std::vector<std::pair<int, double>> walls = {{3, 0.6}, {5, -1.5}};
  const int w = p.Advance(0.0, 1.0, [&] { return walls; });  // bad from the first update
  ASSERT_TRUE(w == 3 || w == 5);
  const double off = (w == 3 ? 0.6 : -1.5);
  const double e1 = p.Emit(0.0, 0.0, off).error;
  ASSERT_EQ(p.Advance(0.1, 1.0, [&] { return walls; }), w);
  const double e2 = p.Emit(0.0, 0.0, 1.2 * off).error;
  // The offset is β · (image offset) with a fixed β in [0.3, 1]: it scales with the geometry.
  EXPECT_NEAR(e2 / e1, 1.2, 1e-9);
  EXPECT_GE(e1 / off, 0.3 - 1e-12);
  EXPECT_LE(e1 / off, 1.0 + 1e-12);
}

}  // namespace
}  // namespace viwid::sim
