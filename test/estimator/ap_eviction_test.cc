// The AP table under a flood of AP identities (ap_eviction.h): a full table
// gives up its least recently seen buffering entry for a new identity, never
// an AP with a position, and never grows past options.max_aps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "fixtures.h"
#include "viwid/estimator/ap_eviction.h"
#include "viwid/estimator/smoother.h"

namespace viwid::est {
namespace {

using testing::CirclePose;
using testing::Planar;
using testing::TrueAzimuth;

// APs 0 and 1 are heard from the start, AP 2 (the real AP that comes into
// range later) from kLateApS on.
const std::vector<Eigen::Vector3d> kAps = {
    {2.0, 3.0, 2.5}, {-3.0, -2.0, 2.5}, {1.0, -1.5, 2.5}};
constexpr double kLateApS = 50.0;
constexpr double kEndS = 110.0;
constexpr int kFloodIds = 10000;

struct FloodRun {
  std::vector<Eigen::Isometry3d> poses;  // published, one per odometry sample
  std::vector<ApEstimate> map;
  EstimatorStats stats;
  size_t max_table = 0;     // largest AP table seen after any input
  int too_many_aps = 0;     // bearings refused for a full table
  int real_refused = 0;     // bearings of APs 0-2 refused for any reason but the gate
};

// Circle at 0.5 m/s with drifting odometry (a slow yaw drift about the
// origin); the real APs' bearings every 0.1 s. flood: kFloodIds random
// identities, one bearing each at a random azimuth, spread evenly over
// [2 s, kEndS) and sent between the real bearings and the odometry.
FloodRun Drive(bool flood) {
  EstimatorOptions o;
  o.window_s = 10.0;
  Estimator est(o);
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> azimuth(-M_PI, M_PI);
  const double dt = 0.05;
  const int ticks = static_cast<int>(kEndS / dt);
  const int flood_start = static_cast<int>(2.0 / dt);
  int flood_sent = 0;
  FloodRun run;
  for (int k = 0; k < ticks; ++k) {
    const double t = k * dt;
    const int64_t t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    const Eigen::Isometry3d truth = CirclePose(t, 4.0, 0.5);
    if (k % 2 == 0 && k > 0) {  // from the second odometry sample on
      for (int j = 0; j < 3; ++j) {
        if (j == 2 && t < kLateApS) continue;
        BearingMeasurement b;
        b.t_ns = t_ns;
        b.ap_id = testing::ApName(j);
        b.azimuth_rad = WrapAngle(TrueAzimuth(truth, o.body_T_array, kAps[j]) +
                                  0.02 * std::sin(1.3 * k + j));
        const InputResult r = est.AddBearing(b);
        if (r == InputResult::kRejectedTooManyAps) ++run.too_many_aps;
        if (r != InputResult::kAccepted && r != InputResult::kBuffered &&
            r != InputResult::kRejectedGated) {
          ++run.real_refused;
        }
      }
    }
    // Flood ids due by this tick (an even spread over the ticks after 2 s).
    const int due = flood && k >= flood_start
                        ? static_cast<int>(static_cast<int64_t>(kFloodIds) * (k - flood_start + 1) /
                                           (ticks - flood_start))
                        : 0;
    for (; flood_sent < due; ++flood_sent) {
      BearingMeasurement b;
      b.t_ns = t_ns;
      char id[32];
      std::snprintf(id, sizeof(id), "flood-%016llx", static_cast<unsigned long long>(rng()));
      b.ap_id = id;
      b.azimuth_rad = azimuth(rng);
      if (est.AddBearing(b) == InputResult::kRejectedTooManyAps) ++run.too_many_aps;
      run.max_table = std::max(run.max_table, est.smoother().aps().size());
    }
    OdometrySample s;
    s.t_ns = t_ns;
    s.odom_T_body = Planar(0.0, 0.0, 0.002 * t) * truth;
    run.poses.push_back(est.AddOdometry(s).map_T_body);
    run.max_table = std::max(run.max_table, est.smoother().aps().size());
    EXPECT_LE(est.Stats().num_aps, o.max_aps);
  }
  EXPECT_EQ(flood_sent, flood ? kFloodIds : 0);
  run.map = est.ApMap();
  run.stats = est.Stats();
  return run;
}

const ApEstimate* Find(const std::vector<ApEstimate>& map, const std::string& id) {
  for (const ApEstimate& e : map) {
    if (e.ap_id == id) return &e;
  }
  return nullptr;
}

TEST(ApEviction, AFloodOfIdentitiesNeitherKeepsANewApOutNorMovesTheMap) {
  const FloodRun quiet = Drive(false);
  const FloodRun flooded = Drive(true);

  // Without the flood: the three APs are placed (else the comparison says
  // nothing), nothing is evicted.
  EXPECT_EQ(quiet.stats.aps_evicted, 0u);
  for (int j = 0; j < 3; ++j) {
    const ApEstimate* a = Find(quiet.map, testing::ApName(j));
    ASSERT_NE(a, nullptr) << j;
    EXPECT_EQ(a->state, ApState::kActive) << j;
    EXPECT_LT((a->position - kAps[j]).head<2>().norm(), 0.5) << j;
  }

  // The flood: the table stays at its bound, every new identity finds room,
  // and no real AP ever lost its slot — the evictions are exactly the flood
  // identities beyond the 253 free slots (each real AP was counted once).
  EXPECT_LE(flooded.max_table, 256u);
  EXPECT_EQ(flooded.stats.num_aps, 256u);
  EXPECT_EQ(flooded.too_many_aps, 0);
  EXPECT_EQ(flooded.real_refused, 0);
  EXPECT_EQ(flooded.stats.aps_evicted, static_cast<uint64_t>(kFloodIds + 3 - 256));

  // The AP that came into range during the flood is initialized and placed,
  // and the map and the trajectory are those of the quiet run: the flood's
  // bearings stay on their buffering APs, which are not in the problem
  // (measured: 1e-12 m apart, round-off of the reused slot's order).
  for (int j = 0; j < 3; ++j) {
    const ApEstimate* a = Find(flooded.map, testing::ApName(j));
    ASSERT_NE(a, nullptr) << j;
    EXPECT_EQ(a->state, ApState::kActive) << j;
    EXPECT_LT((a->position - kAps[j]).head<2>().norm(), 0.5) << j;
    EXPECT_LT((a->position - Find(quiet.map, testing::ApName(j))->position).norm(), 1e-6) << j;
  }
  ASSERT_EQ(flooded.poses.size(), quiet.poses.size());
  double worst_m = 0.0;
  for (size_t i = 0; i < quiet.poses.size(); ++i) {
    worst_m = std::max(worst_m,
                       (flooded.poses[i].translation() - quiet.poses[i].translation()).norm());
  }
  std::printf("flood: worst pose difference %.3g m, AP differences", worst_m);
  for (int j = 0; j < 3; ++j) {
    std::printf(" %.3g", (Find(flooded.map, testing::ApName(j))->position -
                          Find(quiet.map, testing::ApName(j))->position).norm());
  }
  std::printf(" m\n");
  EXPECT_LT(worst_m, 1e-6);
}

// Entries with a position are never evicted: with the table full of placed
// APs a new identity is refused (counted as too_many_aps), the map untouched.
TEST(ApEviction, APlacedApIsNeverEvictedForANewIdentity) {
  EstimatorOptions o;
  o.window_s = 10.0;
  o.max_aps = 2;
  Estimator est(o);
  int refused = 0, strangers = 0;
  for (int k = 0; k * 0.05 < 40.0; ++k) {
    const double t = k * 0.05;
    const int64_t t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    const Eigen::Isometry3d pose = CirclePose(t, 4.0, 0.5);
    if (k % 2 == 0) {
      for (int j = 0; j < 2; ++j) {
        BearingMeasurement b;
        b.t_ns = t_ns;
        b.ap_id = testing::ApName(j);
        b.azimuth_rad = TrueAzimuth(pose, o.body_T_array, kAps[j]);
        est.AddBearing(b);
      }
      if (est.Stats().num_aps_active == 2) {
        BearingMeasurement stranger;
        stranger.t_ns = t_ns;
        stranger.ap_id = "stranger-" + std::to_string(k);
        stranger.azimuth_rad = 0.5;
        ++strangers;
        if (est.AddBearing(stranger) == InputResult::kRejectedTooManyAps) ++refused;
      }
    }
    OdometrySample s;
    s.t_ns = t_ns;
    s.odom_T_body = pose;
    est.AddOdometry(s);
  }
  EXPECT_GT(strangers, 100);
  EXPECT_EQ(refused, strangers);
  EXPECT_EQ(est.Stats().aps_evicted, 0u);
  ASSERT_EQ(est.smoother().aps().size(), 2u);
  for (const ApTrack& ap : est.smoother().aps()) EXPECT_EQ(ap.state, ApState::kActive) << ap.id;
}

// The order is the arrival of bearings, not their sensor time: a flood
// stamped in the future does not outrank an AP heard after it.
TEST(ApEviction, TheLeastRecentlyHeardBufferingEntryGoes) {
  std::vector<ApTrack> aps(4);
  const ApState states[] = {ApState::kActive, ApState::kBuffering, ApState::kDormant,
                            ApState::kBuffering};
  const uint64_t heard[] = {1, 30, 2, 20};
  for (int i = 0; i < 4; ++i) {
    aps[i].index = i;
    aps[i].state = states[i];
    aps[i].heard_seq = heard[i];
    aps[i].last_seen_ns = 1000 - i;  // sensor time: not what decides
  }
  EXPECT_EQ(PickApToEvict(aps), 3);
  aps[3].heard_seq = 40;
  EXPECT_EQ(PickApToEvict(aps), 1);
  aps[1].state = aps[3].state = ApState::kActive;
  EXPECT_EQ(PickApToEvict(aps), -1);
  EXPECT_EQ(PickApToEvict({}), -1);
}

// A flood stamped ahead of the clock still gives way to an AP heard since.
TEST(ApEviction, FutureStampedIdentitiesDoNotOutrankARealAp) {
  EstimatorOptions o;
  o.max_aps = 4;
  Estimator est(o);
  OdometrySample s;
  s.odom_T_body = Eigen::Isometry3d::Identity();
  s.t_ns = 1'000'000'000;
  est.AddOdometry(s);
  BearingMeasurement b;
  b.azimuth_rad = 0.3;
  b.t_ns = 1'000'000'000;
  b.ap_id = "real";
  EXPECT_EQ(est.AddBearing(b), InputResult::kBuffered);
  b.t_ns = 9'000'000'000;  // pending: ahead of the odometry
  for (int i = 0; i < 3; ++i) {
    b.ap_id = "future-" + std::to_string(i);
    EXPECT_EQ(est.AddBearing(b), InputResult::kBuffered);
  }
  b.t_ns = 1'000'000'000;
  b.ap_id = "real";  // heard again: now the most recent
  EXPECT_EQ(est.AddBearing(b), InputResult::kBuffered);
  b.t_ns = 9'000'000'000;
  b.ap_id = "future-3";
  EXPECT_EQ(est.AddBearing(b), InputResult::kBuffered);
  EXPECT_EQ(est.Stats().aps_evicted, 1u);
  std::vector<std::string> ids;
  for (const ApTrack& ap : est.smoother().aps()) ids.push_back(ap.id);
  EXPECT_NE(std::find(ids.begin(), ids.end(), "real"), ids.end());
  EXPECT_EQ(std::find(ids.begin(), ids.end(), "future-0"), ids.end());
}

}  // namespace
}  // namespace viwid::est
