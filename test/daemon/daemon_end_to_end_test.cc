// End to end: a simulated run (odometry + raw CSI) replayed into a real viwidd
// over ipc sockets; the corrected poses arrive one per odometry message and
// beat odometry alone, carry their 6x6 covariance, and they equal the
// in-process Pipeline's (what `viwid run` computes) for the same input order.
#include <gtest/gtest.h>

#include <cmath>

#include "daemon_harness.h"
#include "sim_feed.h"
#include "viwid/daemon/pipeline.h"
#include "viwid/daemon/translate.h"
#include "viwid/io/config.h"

namespace viwid::daemon::testing {
namespace {

// Solves end by the iteration bound, not the wall-clock budget, so the daemon
// and the in-process run compute the same thing.
constexpr char kDeterministicSolves[] = "estimator { max_solve_time_s: 10 }\n";

// Replays `duration_s` of simulated odometry + raw CSI into a viwidd and
// checks the poses against the truth and against the in-process Pipeline on
// the same input.
void CheckCsiRun(double duration_s) {
  FeedOptions fo;
  fo.duration_s = duration_s;
  fo.odometry_drift_scale = 2.0;
  fo.csi = true;
  const Feed feed = MakeFeed(fo);
  const std::string config_text =
      MatchingConfigText(feed.run) + kDeterministicSolves;

  DaemonProcess d;
  d.SetConfig(config_text);
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  Subscriber sub(d.context(), d.publish_endpoint(), {"pose", "status"});
  ASSERT_TRUE(WaitForTopic(&sub, "status", std::chrono::seconds(5)));
  Producer producer(d.context(), d.input_endpoint());
  std::vector<v1::PoseEstimate> poses;
  ASSERT_TRUE(Replay(&producer, &sub, feed.envelopes, 50, &poses)) << poses.size();

  // One pose per odometry message, with the odometry's timestamps, in order.
  ASSERT_EQ(poses.size(), feed.num_odometry);
  std::map<int64_t, Eigen::Isometry3d> estimate;
  int64_t previous = 0;
  size_t with_covariance = 0;
  for (const auto& p : poses) {
    EXPECT_GT(p.timestamp_ns(), previous);
    previous = p.timestamp_ns();
    EXPECT_EQ(feed.truth.count(p.timestamp_ns()), 1u);
    EXPECT_GT(p.latency_ns(), 0);
    estimate[p.timestamp_ns()] = ToIsometry(p.pose());
    // 6x6 once the first solve ran (estimator.pose_covariance, on by default),
    // empty ("unknown") before.
    if (p.covariance_size() == 0) continue;
    ASSERT_EQ(p.covariance_size(), 36);
    ++with_covariance;
    for (int r = 0; r < 6; ++r) {
      EXPECT_GT(p.covariance(r * 6 + r), 0.0);
      for (int c = 0; c < 6; ++c) EXPECT_EQ(p.covariance(r * 6 + c), p.covariance(c * 6 + r));
    }
  }
  EXPECT_GT(with_covariance, poses.size() * 9 / 10);
  EXPECT_EQ(poses.back().covariance_size(), 36);
  const XyErrors est = CompareXy(estimate, feed.truth);
  const XyErrors odo = CompareXy(feed.odometry, feed.truth);
  std::cout << "daemon XY error median " << est.median << " m, p90 " << est.p90
            << " m; odometry alone median " << odo.median << " m, p90 " << odo.p90 << " m"
            << std::endl;
  EXPECT_LT(est.median, odo.median);
  EXPECT_LT(est.p90, odo.p90);
  EXPECT_GT(poses.back().num_aps(), 0u);
  EXPECT_NE(poses.back().flags() & v1::POSE_FLAG_WIFI_CORRECTED, 0u);

  auto s = d.Status();
  ASSERT_TRUE(s.has_value());
  EXPECT_GT(s->bearings_emitted(), 1000u);
  EXPECT_EQ(MapValue(s->received(), "odometry"), feed.num_odometry);
  uint64_t dropped = 0;
  for (const auto& [k, v] : s->dropped()) dropped += v;
  EXPECT_EQ(dropped, 0u) << s->DebugString();
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0) << d.Log();

  // The same input order through the in-process Pipeline gives the same poses.
  v1::DaemonConfig config;
  ASSERT_TRUE(io::ParseDaemonConfig(config_text, "test", &config, &error)) << error;
  PipelineOptions options;
  ASSERT_TRUE(MakePipelineOptions(config, &options, &error)) << error;
  DaemonCounters counters;
  auto pipeline = Pipeline::Create(options, &counters, &error);
  ASSERT_NE(pipeline, nullptr) << error;
  PipelineOutput out;
  size_t i = 0;
  double max_diff = 0.0, max_cov_diff = 0.0;
  for (const auto& e : feed.envelopes) {
    out.Clear();
    pipeline->Process(e, &out);
    for (const auto& p : out.poses) {
      ASSERT_LT(i, poses.size());
      ASSERT_EQ(p.timestamp_ns(), poses[i].timestamp_ns());
      const Eigen::Isometry3d a = ToIsometry(p.pose()), b = ToIsometry(poses[i].pose());
      max_diff = std::max(max_diff, (a.translation() - b.translation()).norm());
      ASSERT_EQ(p.covariance_size(), poses[i].covariance_size());
      for (int k = 0; k < p.covariance_size(); ++k)
        max_cov_diff = std::max(max_cov_diff, std::abs(p.covariance(k) - poses[i].covariance(k)));
      ++i;
    }
  }
  EXPECT_EQ(i, poses.size());
  EXPECT_LT(max_diff, 1e-9);
  EXPECT_LT(max_cov_diff, 1e-12);  // m², rad²: the same covariances too
}

TEST(DaemonEndToEnd, CsiRunGivesPosesAtTheOdometryRateBetterThanOdometry) { CheckCsiRun(120); }

}  // namespace
}  // namespace viwid::daemon::testing
