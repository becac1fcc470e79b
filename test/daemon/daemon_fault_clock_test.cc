// Jumps of the producers' sensor clock (docs/daemon.md, "Ordering" and
// "Faults"): a few messages an hour in the past are rejected as late and
// counted; a clock that really restarted (a consistent run of
// epoch_confirm_count = 20 odometry samples far from the current time) becomes
// a new epoch after 19 rejected samples; a control reset accepts the new time
// at once; a single message hours in the future is rejected and does not move
// the ordering, so the next normal messages are all accepted.
#include <functional>
#include <optional>

#include <gtest/gtest.h>

#include "daemon_harness.h"

namespace viwid::daemon::testing {
namespace {

constexpr int64_t kS = 1'000'000'000;
constexpr int64_t kStep = 20'000'000;  // 50 Hz odometry

class DaemonFaultClock : public ::testing::Test {
 protected:
  void SetUp() override {
    d_.SetConfig("publish { status_interval_s: 0.2 }\n");
    std::string error;
    ASSERT_TRUE(d_.Start(&error)) << error;
    sub_.emplace(d_.context(), d_.publish_endpoint(), std::vector<std::string>{"pose", "status"});
    ASSERT_TRUE(WaitForTopic(&*sub_, "status", std::chrono::seconds(5)));
    producer_.emplace(d_.context(), d_.input_endpoint());
  }

  // Sends `count` odometry samples from t (step 20 ms); returns the poses
  // that come back within a short wait (expected: `expect`).
  std::vector<v1::PoseEstimate> Odometry(int64_t t, int count, size_t expect) {
    for (int i = 0; i < count; ++i)
      EXPECT_TRUE(producer_->Send(OdometryAt(t + i * kStep, 0, 0, 0)));
    std::vector<v1::PoseEstimate> poses;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    // Waits for `expect` poses, then a little more to catch extra ones.
    auto until = deadline;
    while (std::chrono::steady_clock::now() < until) {
      auto m = sub_->Receive(std::chrono::milliseconds(20));
      if (m && m->first == "pose") {
        v1::PoseEstimate p;
        if (p.ParseFromString(m->second)) poses.push_back(p);
      }
      if (poses.size() >= expect && until == deadline) {
        until = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
      }
    }
    return poses;
  }

  v1::Status StatusWhen(const std::function<bool(const v1::Status&)>& pred) {
    auto s = WaitForStatus(&d_, pred, std::chrono::seconds(5));
    EXPECT_TRUE(s.has_value());
    return s.value_or(v1::Status());
  }

  DaemonProcess d_;
  std::optional<Subscriber> sub_;
  std::optional<Producer> producer_;
};

uint64_t Rejected(const v1::Status& s, const std::string& key) {
  return MapValue(s.rejected(), key);
}
uint64_t Epochs(const v1::Status& s) { return MapValue(s.counters(), "pipeline/epoch_changes"); }

TEST_F(DaemonFaultClock, BackwardsIsRejectedAndARestartedClockBecomesANewEpoch) {
  const int64_t t0 = 10000 * kS;
  ASSERT_EQ(Odometry(t0, 50, 50).size(), 50u);
  int64_t t = t0 + 50 * kStep;

  // A few samples an hour back: rejected, counted, no poses, no epoch.
  EXPECT_EQ(Odometry(t - 3600 * kS, 5, 0).size(), 0u);
  auto s = StatusWhen([](const v1::Status& st) { return Rejected(st, "odometry/late") == 5; });
  EXPECT_EQ(Rejected(s, "odometry/late"), 5u) << s.DebugString();
  // Normal time goes on as if nothing happened.
  ASSERT_EQ(Odometry(t, 20, 20).size(), 20u);
  t += 20 * kStep;
  EXPECT_EQ(Epochs(d_.Status().value_or(v1::Status())), 0u);

  // The producer's clock restarted near zero and stays there: 19 samples are
  // rejected, the 20th starts a new epoch and is accepted with the rest.
  const std::vector<v1::PoseEstimate> after = Odometry(5 * kS, 30, 11);
  ASSERT_EQ(after.size(), 11u);
  EXPECT_EQ(after.front().timestamp_ns(), 5 * kS + 19 * kStep);
  s = StatusWhen([](const v1::Status& st) { return Epochs(st) == 1; });
  EXPECT_EQ(Epochs(s), 1u);
  EXPECT_EQ(Rejected(s, "odometry/late"), 5u + 19u) << s.DebugString();
  EXPECT_EQ(s.last_sensor_time_ns(), 5 * kS + 29 * kStep);
  EXPECT_TRUE(d_.WaitForLog("sensor clock jumped", std::chrono::seconds(2))) << d_.Log();

  // A control reset (what a producer that knows it restarted should ask
  // for) takes the next time at once, however far back.
  v1::Request reset;
  reset.mutable_reset()->set_keep_map(true);
  auto reply = d_.Request(reset);
  ASSERT_TRUE(reply && reply->ok());
  ASSERT_EQ(Odometry(1 * kS, 10, 10).size(), 10u);
  s = StatusWhen(
      [](const v1::Status& st) { return st.last_sensor_time_ns() == 1 * kS + 9 * kStep; });
  EXPECT_EQ(Epochs(s), 1u);
  EXPECT_EQ(Rejected(s, "odometry/late"), 24u);
  EXPECT_EQ(d_.Terminate(std::chrono::seconds(2)), 0);
}

TEST_F(DaemonFaultClock, ASingleFarFutureMessageDoesNotPoisonTheOrdering) {
  const int64_t t0 = 10000 * kS;
  ASSERT_EQ(Odometry(t0, 50, 50).size(), 50u);
  int64_t t = t0 + 50 * kStep;
  // Three hours ahead: an odometry sample and a bearing.
  ASSERT_TRUE(producer_->Send(BearingAt(t + 3 * 3600 * kS, "02:00:00:00:00:07", 0.5)));
  EXPECT_EQ(Odometry(t + 3 * 3600 * kS, 1, 0).size(), 0u);
  // The next normal samples are all accepted: the reference did not move.
  ASSERT_EQ(Odometry(t, 50, 50).size(), 50u);
  t += 50 * kStep;
  auto s = StatusWhen([&](const v1::Status& st) {
    return st.last_sensor_time_ns() == t - kStep && Rejected(st, "bearing/far_future") == 1;
  });
  EXPECT_EQ(Rejected(s, "odometry/far_future"), 1u) << s.DebugString();
  EXPECT_EQ(Rejected(s, "bearing/far_future"), 1u) << s.DebugString();
  EXPECT_EQ(Rejected(s, "odometry/late"), 0u);
  EXPECT_EQ(s.last_sensor_time_ns(), t - kStep);
  EXPECT_EQ(Epochs(s), 0u);
  // Bearings at normal times are still taken in order (not late).
  ASSERT_TRUE(producer_->Send(BearingAt(t + 10 * kStep, "02:00:00:00:00:07", 0.5)));
  ASSERT_EQ(Odometry(t, 20, 20).size(), 20u);
  t += 20 * kStep;
  s = StatusWhen([](const v1::Status& st) { return MapValue(st.received(), "bearing") == 2; });
  EXPECT_EQ(Rejected(s, "bearing/late"), 0u) << s.DebugString();

  // The worst case: the far-future sample is the very first odometry after
  // a reset. It defines the time, so the normal samples are late until 20
  // consistent ones make a new epoch (at 50 Hz: 0.4 s without poses).
  v1::Request reset;
  reset.mutable_reset()->set_keep_map(true);
  auto reply = d_.Request(reset);
  ASSERT_TRUE(reply && reply->ok());
  EXPECT_EQ(Odometry(t + 3 * 3600 * kS, 1, 1).size(), 1u);
  const auto poses = Odometry(t, 30, 11);
  ASSERT_EQ(poses.size(), 11u);
  EXPECT_EQ(poses.front().timestamp_ns(), t + 19 * kStep);
  s = StatusWhen([](const v1::Status& st) { return Epochs(st) == 1; });
  EXPECT_EQ(Epochs(s), 1u);
  EXPECT_EQ(Rejected(s, "odometry/late"), 19u) << s.DebugString();
  EXPECT_EQ(d_.Terminate(std::chrono::seconds(2)), 0);
}

}  // namespace
}  // namespace viwid::daemon::testing
