#include "viwid/daemon/time_ordering.h"

#include <gtest/gtest.h>

namespace viwid::daemon {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kS = 1'000'000'000;

TimeOrderingOptions Opts() {
  TimeOrderingOptions o;
  o.lateness_ns = 100 * kMs;
  o.max_future_ns = 10 * kS;
  o.epoch_confirm_count = 5;
  return o;
}

TEST(TimeOrdering, OdometryMustIncrease) {
  TimeOrdering t(Opts());
  EXPECT_EQ(t.AdmitOdometry(100 * kS), Admission::kAccepted);
  EXPECT_EQ(t.AdmitOdometry(100 * kS), Admission::kLate);  // duplicate
  EXPECT_EQ(t.AdmitOdometry(99 * kS), Admission::kLate);
  EXPECT_EQ(t.AdmitOdometry(101 * kS), Admission::kAccepted);
  EXPECT_EQ(t.newest_odometry_ns(), 101 * kS);
}

TEST(TimeOrdering, FarFutureRejected) {
  TimeOrdering t(Opts());
  ASSERT_EQ(t.AdmitOdometry(100 * kS), Admission::kAccepted);
  EXPECT_EQ(t.AdmitOdometry(111 * kS), Admission::kFarFuture);
  EXPECT_EQ(t.AdmitBuffered(111 * kS), Admission::kFarFuture);
  EXPECT_EQ(t.AdmitOdometry(109 * kS), Admission::kAccepted);
  EXPECT_EQ(t.AdmitBuffered(118 * kS), Admission::kAccepted);  // reference moved
}

TEST(TimeOrdering, BufferedLateAfterItsReleaseSlot) {
  TimeOrdering t(Opts());
  ASSERT_EQ(t.AdmitOdometry(10 * kS), Admission::kAccepted);
  int64_t threshold = 0;
  ASSERT_TRUE(t.ReleaseThreshold(&threshold));
  EXPECT_EQ(threshold, 10 * kS - 100 * kMs);
  EXPECT_EQ(t.AdmitBuffered(10 * kS - 50 * kMs), Admission::kAccepted);  // within lateness
  EXPECT_EQ(t.AdmitBuffered(10 * kS - 150 * kMs), Admission::kLate);     // slot passed
  // A forced release moves the lower bound as well.
  t.OnReleased(10 * kS - 20 * kMs);
  EXPECT_EQ(t.AdmitBuffered(10 * kS - 30 * kMs), Admission::kLate);
  EXPECT_EQ(t.AdmitBuffered(10 * kS - 20 * kMs), Admission::kAccepted);  // equal time is fine
}

TEST(TimeOrdering, NothingReleasedBeforeOdometry) {
  TimeOrdering t(Opts());
  int64_t threshold = 0;
  EXPECT_FALSE(t.ReleaseThreshold(&threshold));
  EXPECT_EQ(t.AdmitBuffered(5 * kS), Admission::kAccepted);
  // The first buffered message is the reference until odometry arrives.
  EXPECT_EQ(t.AdmitBuffered(16 * kS), Admission::kFarFuture);
}

TEST(TimeOrdering, ConsistentRunOfFarFutureOdometryStartsNewEpoch) {
  TimeOrdering t(Opts());
  ASSERT_EQ(t.AdmitOdometry(100 * kS), Admission::kAccepted);
  const int64_t jump = 5000 * kS;
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(t.AdmitOdometry(jump + i * 10 * kMs), Admission::kFarFuture) << i;
  }
  EXPECT_EQ(t.AdmitOdometry(jump + 40 * kMs), Admission::kNewEpoch);
  EXPECT_EQ(t.epoch_changes(), 1u);
  EXPECT_EQ(t.newest_odometry_ns(), jump + 40 * kMs);
  EXPECT_EQ(t.AdmitOdometry(jump + 50 * kMs), Admission::kAccepted);
  EXPECT_EQ(t.AdmitOdometry(101 * kS), Admission::kLate);  // the old clock is gone
}

TEST(TimeOrdering, BackwardJumpStartsNewEpochToo) {
  TimeOrdering t(Opts());
  ASSERT_EQ(t.AdmitOdometry(5000 * kS), Admission::kAccepted);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(t.AdmitOdometry(100 * kS + i * kMs), Admission::kLate);
  EXPECT_EQ(t.AdmitOdometry(100 * kS + 4 * kMs), Admission::kNewEpoch);
}

TEST(TimeOrdering, GoodOdometryInterleavedPreventsEpochChange) {
  // A producer with a wrong clock next to a healthy one never wins.
  TimeOrdering t(Opts());
  int64_t good = 100 * kS;
  ASSERT_EQ(t.AdmitOdometry(good), Admission::kAccepted);
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(t.AdmitOdometry(9000 * kS + i * kMs), Admission::kFarFuture);
    good += 10 * kMs;
    EXPECT_EQ(t.AdmitOdometry(good), Admission::kAccepted);
  }
  EXPECT_EQ(t.epoch_changes(), 0u);
}

TEST(TimeOrdering, InconsistentFarTimesDoNotStartEpoch) {
  // Random garbage far away is not a clock: each candidate restarts the run.
  TimeOrdering t(Opts());
  ASSERT_EQ(t.AdmitOdometry(100 * kS), Admission::kAccepted);
  for (int i = 0; i < 20; ++i) {
    const int64_t far = (i % 2 == 0 ? 9000 : 7000) * kS + i * kMs;
    EXPECT_NE(t.AdmitOdometry(far), Admission::kNewEpoch);
  }
  EXPECT_EQ(t.epoch_changes(), 0u);
}

TEST(TimeOrdering, SlightlyLateDuplicatesAreNotEpochCandidates) {
  TimeOrdering t(Opts());
  ASSERT_EQ(t.AdmitOdometry(100 * kS), Admission::kAccepted);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(t.AdmitOdometry(99 * kS), Admission::kLate);
  EXPECT_EQ(t.epoch_changes(), 0u);
}

TEST(TimeOrdering, ExtremeTimestampsDoNotOverflow) {
  TimeOrdering t(Opts());
  ASSERT_EQ(t.AdmitOdometry(INT64_MAX - 1), Admission::kAccepted);
  EXPECT_EQ(t.AdmitBuffered(INT64_MAX), Admission::kAccepted);
  EXPECT_EQ(t.AdmitOdometry(INT64_MAX), Admission::kAccepted);
  TimeOrdering u(Opts());
  ASSERT_EQ(u.AdmitOdometry(1), Admission::kAccepted);
  int64_t threshold = 0;
  ASSERT_TRUE(u.ReleaseThreshold(&threshold));
  EXPECT_LT(threshold, 1);
}

TEST(TimeOrdering, ResetForgetsHistory) {
  TimeOrdering t(Opts());
  ASSERT_EQ(t.AdmitOdometry(100 * kS), Admission::kAccepted);
  t.Reset();
  EXPECT_FALSE(t.has_odometry());
  EXPECT_EQ(t.AdmitOdometry(1 * kS), Admission::kAccepted);
}

}  // namespace
}  // namespace viwid::daemon
