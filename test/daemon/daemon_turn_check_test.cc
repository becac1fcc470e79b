// The array self-check through a real viwidd over ZeroMQ: simulated raw CSI
// of the 19 mm square, replayed once into a daemon configured with the right
// layout and once into one configured with WiROS's antenna order (the same
// positions, permuted). Status.turn_consistency says which is which, per AP
// and overall, and the wrong one's log carries the warning once.
#include <gtest/gtest.h>

#include <iostream>

#include "daemon_harness.h"
#include "sim_feed.h"

namespace viwid::daemon::testing {
namespace {

size_t Count(const std::string& haystack, const std::string& needle) {
  size_t n = 0;
  for (size_t at = haystack.find(needle); at != std::string::npos;
       at = haystack.find(needle, at + 1)) {
    ++n;
  }
  return n;
}

// Replays the feed into a daemon with `config_text`; the final status and the log.
void RunDaemon(const Feed& feed, const std::string& config_text, v1::Status* status,
               std::string* log) {
  DaemonProcess d;
  d.SetConfig(config_text);
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  Subscriber sub(d.context(), d.publish_endpoint(), {"pose", "status"});
  ASSERT_TRUE(WaitForTopic(&sub, "status", std::chrono::seconds(5)));
  Producer producer(d.context(), d.input_endpoint());
  std::vector<v1::PoseEstimate> poses;
  ASSERT_TRUE(Replay(&producer, &sub, feed.envelopes, 50, &poses)) << poses.size();
  // The status snapshot is refreshed every 50 ms: wait for the last turns.
  auto s = WaitForStatus(
      &d, [](const v1::Status& st) { return st.turn_consistency().overall().turns() >= 24; },
      std::chrono::seconds(5));
  ASSERT_TRUE(s.has_value());
  *status = *s;
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0) << d.Log();
  *log = d.Log();
  std::cout << s->turn_consistency().ShortDebugString() << std::endl;
}

TEST(DaemonTurnCheck, StatusTellsTheRightLayoutFromAPermutedOne) {
  FeedOptions fo;
  fo.duration_s = 200;
  fo.csi = true;
  const Feed feed = MakeFeed(fo);
  const std::string right = MatchingConfigText(feed.run);
  std::string permuted = right;
  const std::string from = "layout: SQUARE_19MM";
  permuted.replace(permuted.find(from), from.size(), "layout: WIROS_SQUARE");

  v1::Status good, bad;
  std::string good_log, bad_log;
  RunDaemon(feed, right, &good, &good_log);
  RunDaemon(feed, permuted, &bad, &bad_log);

  const v1::TurnConsistency& g = good.turn_consistency();
  EXPECT_EQ(g.overall().verdict(), "consistent");
  EXPECT_NEAR(g.overall().median_ratio(), 1.0, 0.15);
  EXPECT_TRUE(g.likely_cause().empty());
  ASSERT_GE(g.aps_size(), 2);
  for (const auto& ap : g.aps()) EXPECT_NE(ap.verdict(), "inconsistent") << ap.ap_id();
  EXPECT_EQ(Count(good_log, "array self-check"), 0u) << good_log;

  const v1::TurnConsistency& b = bad.turn_consistency();
  EXPECT_EQ(b.overall().verdict(), "inconsistent");
  EXPECT_NE(b.likely_cause().find("antenna order"), std::string::npos);
  ASSERT_GE(b.aps_size(), 2);
  for (const auto& ap : b.aps()) EXPECT_NE(ap.verdict(), "consistent") << ap.ap_id();
  EXPECT_EQ(Count(bad_log, "array self-check: over"), 1u) << bad_log;
  EXPECT_NE(bad_log.find("--detect-layout"), std::string::npos);
  // The one-line status (journal, sd_notify) names it too.
  EXPECT_NE(bad_log.find("array self-check: inconsistent"), std::string::npos);
}

}  // namespace
}  // namespace viwid::daemon::testing
