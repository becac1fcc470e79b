// The socket-free Pipeline: ordering, counting, determinism, and that it turns
// simulated odometry + bearings (or raw CSI) into poses better than odometry.
#include "viwid/daemon/pipeline.h"

#include <gtest/gtest.h>

#include <cmath>

#include "daemon_harness.h"
#include "sim_feed.h"
#include "viwid/daemon/translate.h"
#include "viwid/io/config.h"
#include "viwid/io/validate.h"

namespace viwid::daemon {
namespace {

using testing::BearingAt;
using testing::OdometryAt;

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kT0 = 1'700'000'000'000'000'000;

std::unique_ptr<Pipeline> MakePipeline(const v1::DaemonConfig& config, DaemonCounters* counters) {
  PipelineOptions o;
  std::string error;
  EXPECT_TRUE(MakePipelineOptions(config, &o, &error)) << error;
  auto p = Pipeline::Create(o, counters, &error);
  EXPECT_NE(p, nullptr) << error;
  return p;
}

std::unique_ptr<Pipeline> MakePipeline(DaemonCounters* counters) {
  return MakePipeline(io::DefaultDaemonConfig(), counters);
}

TEST(Pipeline, OnePosePerOdometryAtOnce) {
  DaemonCounters c;
  auto p = MakePipeline(&c);
  PipelineOutput out;
  for (int i = 0; i < 20; ++i) {
    out.Clear();
    p->Process(OdometryAt(kT0 + i * 10 * kMs, 0.01 * i, 0, 0), &out);
    ASSERT_EQ(out.poses.size(), 1u) << i;
    EXPECT_EQ(out.poses[0].timestamp_ns(), kT0 + i * 10 * kMs);
    EXPECT_NEAR(out.poses[0].odometry().position().x(), 0.01 * i, 1e-12);
  }
  EXPECT_EQ(p->last_sensor_time_ns(), kT0 + 190 * kMs);
}

// A log that counts from 0: time 0 is a sensor time like any other (the
// first pose is published at 0, and bearings at 0 are released in order).
TEST(Pipeline, TimeZeroIsASensorTime) {
  DaemonCounters c;
  auto p = MakePipeline(&c);
  EXPECT_FALSE(p->has_sensor_time());
  PipelineOutput out;
  EXPECT_TRUE(io::ValidateEnvelope(OdometryAt(0, 0, 0, 0)).ok());  // the daemon's ingress
  p->Process(OdometryAt(0, 0, 0, 0), &out);
  ASSERT_EQ(out.poses.size(), 1u);
  EXPECT_EQ(out.poses[0].timestamp_ns(), 0);
  EXPECT_TRUE(p->has_sensor_time());
  EXPECT_EQ(p->last_sensor_time_ns(), 0);
  p->Process(BearingAt(0, "ap", 0.5), &out);
  out.Clear();
  p->Process(OdometryAt(200 * kMs, 0.1, 0, 0), &out);
  ASSERT_EQ(out.poses.size(), 1u);
  EXPECT_EQ(out.poses[0].timestamp_ns(), 200 * kMs);
  EXPECT_EQ(p->reorder_depth(), 0u);  // the bearing at 0 was released, not held
  EXPECT_TRUE(c.rejected.Snapshot().empty());
}

TEST(Pipeline, BearingsWaitUntilOdometryPassesThemByTheLateness) {
  DaemonCounters c;
  auto p = MakePipeline(&c);  // lateness 0.1 s
  PipelineOutput out;
  p->Process(OdometryAt(kT0, 0, 0, 0), &out);
  p->Process(BearingAt(kT0 + 30 * kMs, "ap", 0.5), &out);
  p->Process(BearingAt(kT0 + 10 * kMs, "ap", 0.5), &out);  // out of order, within lateness
  EXPECT_EQ(p->reorder_depth(), 2u);
  p->Process(OdometryAt(kT0 + 120 * kMs, 0, 0, 0), &out);
  EXPECT_EQ(p->reorder_depth(), 1u);  // 10 ms released, 30 ms not yet
  p->Process(OdometryAt(kT0 + 130 * kMs, 0, 0, 0), &out);
  EXPECT_EQ(p->reorder_depth(), 0u);
  EXPECT_EQ(c.rejected.Get("bearing/late"), 0u);
  // The estimator saw them in order: nothing refused as out of order.
  for (const auto& [k, v] : c.rejected.Snapshot()) {
    EXPECT_EQ(k.find("order"), std::string::npos) << k;
  }
}

TEST(Pipeline, LateAndFarFutureInputsAreCountedByReason) {
  DaemonCounters c;
  auto p = MakePipeline(&c);
  PipelineOutput out;
  p->Process(OdometryAt(kT0 + 1000 * kMs, 0, 0, 0), &out);
  p->Process(OdometryAt(kT0 + 500 * kMs, 0, 0, 0), &out);      // past
  p->Process(OdometryAt(kT0 + 60'000 * kMs, 0, 0, 0), &out);   // far future
  p->Process(BearingAt(kT0 + 100 * kMs, "ap", 0.1), &out);     // missed its slot
  p->Process(BearingAt(kT0 + 60'000 * kMs, "ap", 0.1), &out);  // far future
  EXPECT_EQ(c.rejected.Get("odometry/late"), 1u);
  EXPECT_EQ(c.rejected.Get("odometry/far_future"), 1u);
  EXPECT_EQ(c.rejected.Get("bearing/late"), 1u);
  EXPECT_EQ(c.rejected.Get("bearing/far_future"), 1u);
  EXPECT_EQ(out.poses.size(), 1u);
}

TEST(Pipeline, FlushReleasesEverythingBuffered) {
  DaemonCounters c;
  auto p = MakePipeline(&c);
  PipelineOutput out;
  p->Process(OdometryAt(kT0, 0, 0, 0), &out);
  for (int i = 1; i <= 5; ++i) p->Process(BearingAt(kT0 + i * 10 * kMs, "ap", 0.2), &out);
  EXPECT_EQ(p->reorder_depth(), 5u);
  p->Flush(&out);
  EXPECT_EQ(p->reorder_depth(), 0u);
}

TEST(Pipeline, BufferCapacityForcesReleaseOfTheOldest) {
  v1::DaemonConfig config = io::DefaultDaemonConfig();
  config.mutable_limits()->set_queue_capacity(4);
  DaemonCounters c;
  auto p = MakePipeline(config, &c);
  PipelineOutput out;
  // No odometry: nothing is released by time, so only the bound holds memory.
  for (int i = 0; i < 10; ++i) p->Process(BearingAt(kT0 + i * kMs, "ap", 0.2), &out);
  EXPECT_EQ(p->reorder_depth(), 4u);
  EXPECT_EQ(c.other.Get("pipeline/reorder_forced_release"), 6u);
}

TEST(Pipeline, ClockJumpStartsNewEpochAfterAConsistentRun) {
  DaemonCounters c;
  auto p = MakePipeline(&c);
  PipelineOutput out;
  for (int i = 0; i < 10; ++i) p->Process(OdometryAt(kT0 + i * 10 * kMs, 0, 0, 0), &out);
  out.Clear();
  const int64_t jump = kT0 + 3600'000 * kMs;  // an hour later
  for (int i = 0; i < 40; ++i) p->Process(OdometryAt(jump + i * 10 * kMs, 0, 0, 0), &out);
  EXPECT_EQ(c.other.Get("pipeline/epoch_changes"), 1u);
  EXPECT_EQ(c.rejected.Get("odometry/far_future"), 19u);
  EXPECT_EQ(out.poses.size(), 21u);
  EXPECT_EQ(p->last_sensor_time_ns(), jump + 390 * kMs);
}

TEST(Pipeline, ResetForgetsOrderingHistory) {
  DaemonCounters c;
  auto p = MakePipeline(&c);
  PipelineOutput out;
  p->Process(OdometryAt(kT0 + 5000 * kMs, 0, 0, 0), &out);
  p->Process(BearingAt(kT0 + 5010 * kMs, "ap", 0.2), &out);
  p->Reset(/*keep_map=*/true);
  EXPECT_EQ(p->reorder_depth(), 0u);
  out.Clear();
  p->Process(OdometryAt(kT0, 0, 0, 0), &out);  // earlier than before the reset
  EXPECT_EQ(out.poses.size(), 1u);
  EXPECT_EQ(c.rejected.Get("odometry/late"), 0u);
}

// Runs a feed through a fresh pipeline as viwidd would (validated first).
struct RunResult {
  std::map<int64_t, Eigen::Isometry3d> poses;
  std::vector<v1::PoseEstimate> raw;
  std::vector<v1::Bearing> bearings;
  uint64_t bearings_emitted = 0;
};

RunResult RunFeed(const testing::Feed& feed, const v1::DaemonConfig& config, DaemonCounters* c) {
  auto p = MakePipeline(config, c);
  RunResult r;
  PipelineOutput out;
  for (const auto& e : feed.envelopes) {
    EXPECT_TRUE(io::ValidateEnvelope(e).ok())
        << io::ToString(io::ValidateEnvelope(e).reason) << " " << io::ValidateEnvelope(e).field;
    out.Clear();
    p->Process(e, &out);
    for (const auto& pose : out.poses) {
      r.poses[pose.timestamp_ns()] = ToIsometry(pose.pose());
      r.raw.push_back(pose);
    }
    r.bearings.insert(r.bearings.end(), out.bearings.begin(), out.bearings.end());
  }
  out.Clear();
  p->Flush(&out);
  r.bearings.insert(r.bearings.end(), out.bearings.begin(), out.bearings.end());
  r.bearings_emitted = p->bearings_emitted();
  return r;
}

v1::DaemonConfig ConfigFor(const testing::Feed& feed) {
  v1::DaemonConfig config;
  std::string error;
  EXPECT_TRUE(io::ParseDaemonConfig(testing::MatchingConfigText(feed.run), "test", &config, &error))
      << error;
  // Determinism across processes needs the iteration bound, not the time
  // budget, to end each solve.
  config.mutable_estimator()->set_max_solve_time_s(10.0);
  return config;
}

TEST(Pipeline, SameInputOrderGivesTheSameTrajectory) {
  testing::FeedOptions fo;
  fo.duration_s = 30;
  const testing::Feed feed = testing::MakeFeed(fo);
  const v1::DaemonConfig config = ConfigFor(feed);
  DaemonCounters c1, c2;
  const RunResult a = RunFeed(feed, config, &c1);
  const RunResult b = RunFeed(feed, config, &c2);
  ASSERT_EQ(a.raw.size(), feed.num_odometry);
  ASSERT_EQ(a.raw.size(), b.raw.size());
  for (size_t i = 0; i < a.raw.size(); ++i) {
    ASSERT_EQ(a.raw[i].SerializeAsString(), b.raw[i].SerializeAsString()) << i;
  }
}

TEST(Pipeline, BearingsBeatOdometryAlone) {
  testing::FeedOptions fo;
  // Two minutes of wheel odometry at twice the preset's drift, bearings at
  // 30% of the realistic error model (DESIGN §6): the estimator's accuracy on
  // fully realistic errors is the estimator's benchmark, this checks that the
  // pipeline delivers the information.
  fo.duration_s = 120;
  fo.odometry_drift_scale = 2.0;
  fo.bearing_error_scale = 0.3;
  const testing::Feed feed = testing::MakeFeed(fo);
  DaemonCounters c;
  const RunResult r = RunFeed(feed, ConfigFor(feed), &c);
  ASSERT_EQ(r.poses.size(), feed.num_odometry);
  const auto est = testing::CompareXy(r.poses, feed.truth);
  const auto odo = testing::CompareXy(feed.odometry, feed.truth);
  RecordProperty("estimate_median_m", std::to_string(est.median));
  RecordProperty("odometry_median_m", std::to_string(odo.median));
  std::cout << "estimate median " << est.median << " p90 " << est.p90 << "; odometry median "
            << odo.median << " p90 " << odo.p90 << std::endl;
  EXPECT_LT(est.median, odo.median);
  EXPECT_LT(est.p90, odo.p90);
}

TEST(Pipeline, CsiGoesThroughTheFrontend) {
  testing::FeedOptions fo;
  fo.duration_s = 20;
  fo.csi = true;
  const testing::Feed feed = testing::MakeFeed(fo);
  DaemonCounters c;
  const RunResult r = RunFeed(feed, ConfigFor(feed), &c);
  ASSERT_GT(r.bearings_emitted, 100u);
  EXPECT_EQ(r.bearings.size(), r.bearings_emitted);
  // The frontend's bearings point at the true APs (most of them, multipath).
  std::vector<double> err;
  for (const auto& b : r.bearings) {
    int ap = -1;
    for (size_t i = 0; i < feed.run.aps.size(); ++i) {
      if (feed.run.aps[i].id == b.ap_mac()) ap = static_cast<int>(i);
    }
    ASSERT_GE(ap, 0);
    const Eigen::Isometry3d w_T_a =
        feed.run.trajectory.PoseAt(b.timestamp_ns()) * feed.run.body_T_array;
    const double truth = sim::AzimuthInArray(w_T_a, feed.run.aps[ap].position);
    err.push_back(std::abs(sim::WrapAngle(b.azimuth_rad() - truth)));
  }
  std::sort(err.begin(), err.end());
  std::cout << "frontend bearing |error| median " << err[err.size() / 2] * 180 / M_PI << " deg"
            << std::endl;
  EXPECT_LT(err[err.size() / 2], 15.0 * M_PI / 180.0);
  EXPECT_EQ(r.poses.size(), feed.num_odometry);
}

}  // namespace
}  // namespace viwid::daemon
