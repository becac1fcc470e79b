// `viwid run` (the in-process Pipeline) and the real viwidd produce the same
// trajectory from the same recording, and `viwid replay --fast` delivers the
// recording without loss. The daemon runs as a process on ipc endpoints in a
// temporary directory (the daemon tests' harness), fed by the tool's own
// replay command, observed through the C++ client library's Subscriber.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <map>
#include <thread>

#include "daemon_harness.h"
#include "tool_runner.h"
#include "viwid/client/subscriber.h"
#include "viwid/io/config.h"
#include "viwid/tool/convert.h"
#include "viwid/tool/offline_run.h"
#include "viwid/tool/text.h"

namespace viwid::tool {
namespace {

using testing::Viwid;

// Solves bounded by iterations only: Ceres' wall-clock budget would make the
// result depend on the machine's load (in the daemon and in `run` alike).
constexpr char kConfig[] = R"(
estimator { max_solve_time_s: 1000 }
endpoints { publish_hwm: 100000 }
)";

TEST(RunVsDaemon, SameTrajectoryFromTheSameRecording) {
  daemon::testing::DaemonProcess d;
  const std::string dir = d.dir();
  const std::string rec = dir + "/office.viwidrec";
  ASSERT_EQ(Viwid({"simulate", "--output", rec, "--duration", "150", "--seed", "7", "--odometry",
                   "wheel"}),
            0);
  const std::string config_path = dir + "/viwidd.textproto";
  WriteFileText(config_path, kConfig);
  d.SetConfig(kConfig);
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;

  // Subscribe first and wait until the subscription is live (status is
  // published every second), so no pose is missed.
  client::Subscriber sub(d.publish_endpoint(), {client::kTopicPose, client::kTopicStatus});
  bool live = false;
  for (int i = 0; i < 50 && !live; ++i) {
    auto m = sub.Receive(100);
    live = m && m->topic == client::kTopicStatus;
  }
  ASSERT_TRUE(live) << "no status message from the daemon";

  std::map<int64_t, Eigen::Isometry3d> daemon_poses;
  std::atomic<bool> replay_done{false};
  std::thread collector([&] {
    auto idle_since = std::chrono::steady_clock::now();
    for (;;) {
      auto m = sub.Receive(100);
      if (m && m->topic == client::kTopicPose) {
        const auto& p = std::get<v1::PoseEstimate>(m->value);
        daemon_poses[p.timestamp_ns()] = FromProto(p.pose());
        idle_since = std::chrono::steady_clock::now();
      } else if (replay_done &&
                 std::chrono::steady_clock::now() - idle_since > std::chrono::seconds(2)) {
        return;
      }
    }
  });
  const int replay_rc = Viwid({"replay", rec, "--fast", "--runtime-dir", d.runtime_dir()});
  replay_done = true;
  collector.join();
  ASSERT_EQ(replay_rc, 0);

  v1::DaemonConfig config = io::DefaultDaemonConfig();
  ASSERT_TRUE(io::LoadDaemonConfig(config_path, &config, &error)) << error;
  const OfflineRunResult offline = RunOffline(rec, config);
  ASSERT_GT(offline.online.size(), 1000u);
  // Lossless: one pose per odometry message on both sides.
  ASSERT_EQ(daemon_poses.size(), offline.online.size());
  double max_diff = 0.0, max_rot = 0.0;
  for (const StampedPose& p : offline.online) {
    auto it = daemon_poses.find(p.t_ns);
    ASSERT_NE(it, daemon_poses.end()) << "daemon published no pose at " << p.t_ns;
    max_diff = std::max(max_diff, (it->second.translation() - p.pose.translation()).norm());
    max_rot = std::max(
        max_rot, Eigen::AngleAxisd(it->second.linear().transpose() * p.pose.linear()).angle());
  }
  // The wire carries doubles; only float-free, order-preserving steps in between.
  EXPECT_LT(max_diff, 1e-6);
  EXPECT_LT(max_rot, 1e-6);
  // And the estimate is not trivially the odometry: the APs were used.
  EXPECT_EQ(offline.map.aps_size(), 4);
  EXPECT_EQ(d.Terminate(std::chrono::seconds(5)), 0);
}

}  // namespace
}  // namespace viwid::tool
