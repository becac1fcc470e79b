// The state directory fails under a running daemon: it becomes read-only, or
// full (a file size limit on the daemon: every write beyond it fails with
// EFBIG, the same path as ENOSPC on a full disk, and the kernel raises
// SIGXFSZ). Estimation must go on (every odometry message gets its pose), the
// failure must show in status (checkpoint_error, persistence/checkpoint_failures)
// and in the log, the last good checkpoint must stay intact on disk, and
// checkpointing must resume once the directory is writable again.
//
// Read-only as root: root ignores file permissions, so the daemon runs as the
// unprivileged user "nobody" there (the test drops its privileges for it).
#include <gtest/gtest.h>
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <functional>

#include "fault_helpers.h"
#include "viwid/io/map_file.h"

namespace viwid::daemon::testing {
namespace {

uint64_t Counter(const v1::Status& s, const std::string& name) {
  return MapValue(s.counters(), name);
}

// Runs the shared scenario: map for the first 40% of the feed (its first AP
// gets a position at ~35%), break the directory, feed 20% more (the AP's
// estimate moves, so every checkpoint must write, and fails), heal it, feed
// 20% more. `expected_error` is part of the
// checkpoint_error while broken.
void BreakAndHeal(DaemonProcess* d, const std::function<void()>& do_break,
                  const std::function<void()>& do_heal, const std::string& expected_error,
                  bool run_as_other_user = false) {
  const Feed& feed = OfficeFeed();
  d->SetConfig(FaultConfigText(feed));
  std::string error;
  if (!d->Start(&error)) {
    // Exit 127: exec failed. As "nobody", the build directory may not be
    // readable (e.g. a checkout under /root); that is the test's setup, not
    // the daemon's fault.
    if (run_as_other_user && error.find("(status 32512)") != std::string::npos) {
      GTEST_SKIP() << "viwidd cannot be executed as user nobody here: " << error;
    }
    FAIL() << error;
  }
  Session session(d);
  ASSERT_TRUE(session.live());
  const size_t n = feed.envelopes.size();
  ASSERT_TRUE(session.Replay(Slice(feed.envelopes, 0, n * 4 / 10)));

  // A good checkpoint with APs is on disk.
  std::optional<v1::MapFile> good;
  auto s = WaitForStatus(
      d,
      [&](const v1::Status& st) {
        good = ReadCheckpoint(*d, &error);
        return good && good->map().aps_size() >= 1 && st.checkpoint_error().empty();
      },
      std::chrono::seconds(5));
  ASSERT_TRUE(good.has_value()) << error;
  ASSERT_GE(good->map().aps_size(), 1);
  const int64_t good_checkpoint_ns = s->last_checkpoint_unix_ns();
  const uint64_t written_before = Counter(*s, "persistence/checkpoints_written");

  do_break();
  ASSERT_TRUE(session.Replay(Slice(feed.envelopes, n * 4 / 10, n * 6 / 10)))
      << "poses stopped while the state directory was broken:\n"
      << d->Log();
  s = WaitForStatus(
      d, [](const v1::Status& st) { return !st.checkpoint_error().empty(); },
      std::chrono::seconds(5));
  ASSERT_TRUE(s.has_value()) << "the daemon died:\n" << d->Log();
  EXPECT_NE(s->checkpoint_error().find(expected_error), std::string::npos) << s->checkpoint_error();
  EXPECT_NE(s->checkpoint_error().find(d->state_dir()), std::string::npos) << s->checkpoint_error();
  // Every interval retries and fails; the last success does not move.
  const uint64_t failures = Counter(*s, "persistence/checkpoint_failures");
  EXPECT_GE(failures, 1u);
  const int64_t last_success_ns = s->last_checkpoint_unix_ns();
  EXPECT_GE(last_success_ns, good_checkpoint_ns);
  s = WaitForStatus(
      d,
      [&](const v1::Status& st) {
        return Counter(st, "persistence/checkpoint_failures") >= failures + 2;
      },
      std::chrono::seconds(3));
  ASSERT_TRUE(s.has_value());
  EXPECT_GE(Counter(*s, "persistence/checkpoint_failures"), failures + 2);
  EXPECT_EQ(s->last_checkpoint_unix_ns(), last_success_ns);
  EXPECT_FALSE(s->checkpoint_error().empty());
  EXPECT_TRUE(d->WaitForLog("checkpoint failed (estimation continues", std::chrono::seconds(2)))
      << d->Log();
  // The last good checkpoint is untouched and no temporary file is left.
  auto still = ReadCheckpoint(*d, &error);
  ASSERT_TRUE(still.has_value()) << error;
  EXPECT_EQ(still->SerializeAsString(), good->SerializeAsString());
  EXPECT_EQ(FilesIn(d->state_dir()), std::vector<std::string>{"ap_map.bin"});
  // The estimator kept working: its map moved on from the checkpoint's.
  const std::optional<v1::ApMap> while_broken = d->GetMap();
  ASSERT_TRUE(while_broken.has_value());
  int common = 0;
  EXPECT_GT(MaxXyDifference(good->map(), *while_broken, &common), 0.0);
  EXPECT_EQ(common, good->map().aps_size());

  do_heal();
  ASSERT_TRUE(session.Replay(Slice(feed.envelopes, n * 6 / 10, n * 8 / 10)));
  s = WaitForStatus(
      d,
      [&](const v1::Status& st) {
        return st.checkpoint_error().empty() &&
               Counter(st, "persistence/checkpoints_written") > written_before;
      },
      std::chrono::seconds(5));
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->checkpoint_error(), "") << "checkpointing did not resume";
  EXPECT_GT(s->last_checkpoint_unix_ns(), last_success_ns);
  EXPECT_TRUE(d->WaitForLog("checkpoint healthy again", std::chrono::seconds(2))) << d->Log();
  auto fresh = ReadCheckpoint(*d, &error);
  ASSERT_TRUE(fresh.has_value()) << error;
  EXPECT_GT(fresh->saved_unix_ns(), good->saved_unix_ns());
  EXPECT_GE(fresh->map().aps_size(), good->map().aps_size());
  size_t odometry = 0;
  for (size_t i = 0; i < n * 8 / 10; ++i) odometry += feed.envelopes[i].has_odometry() ? 1 : 0;
  EXPECT_EQ(session.poses().size(), odometry);
  EXPECT_EQ(d->Terminate(std::chrono::seconds(2)), 0) << d->Log();
}

TEST(DaemonFaultStateDir, ReadOnlyIsReportedEstimationGoesOnAndCheckpointingResumes) {
  DaemonProcess d;
  if (geteuid() == 0) {
    const passwd* nobody = getpwnam("nobody");
    if (nobody == nullptr) GTEST_SKIP() << "running as root and there is no user 'nobody'";
    d.RunAs(nobody->pw_uid, nobody->pw_gid);
  }
  const std::string state = d.state_dir();
  BreakAndHeal(
      &d, [&] { ASSERT_EQ(chmod(state.c_str(), 0500), 0); },
      [&] { ASSERT_EQ(chmod(state.c_str(), 0700), 0); }, "Permission denied", geteuid() == 0);
}

TEST(DaemonFaultStateDir, FullIsReportedEstimationGoesOnAndCheckpointingResumes) {
  DaemonProcess d;
  d.LogThroughPipe();  // the limit below must not cut the log off
  BreakAndHeal(
      &d, [&] { ASSERT_TRUE(d.SetRunningFileSizeLimit(16)) << std::strerror(errno); },
      [&] { ASSERT_TRUE(d.SetRunningFileSizeLimit(RLIM_INFINITY)) << std::strerror(errno); },
      "File too large");
}

}  // namespace
}  // namespace viwid::daemon::testing
