// BoundedQueue, ReorderBuffer and Counters: the bounded containers between
// and inside the daemon's threads.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <thread>

#include "viwid/daemon/bounded_queue.h"
#include "viwid/daemon/counters.h"
#include "viwid/daemon/reorder_buffer.h"

namespace viwid::daemon {
namespace {

TEST(BoundedQueue, RefusesWhenFullByCount) {
  BoundedQueue<int> q(3);
  EXPECT_TRUE(q.TryPush(1));
  EXPECT_TRUE(q.TryPush(2));
  EXPECT_TRUE(q.TryPush(3));
  EXPECT_FALSE(q.TryPush(4));
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(*q.TryPop(), 1);
  EXPECT_TRUE(q.TryPush(5));
  EXPECT_EQ(*q.TryPop(), 2);
  EXPECT_EQ(*q.TryPop(), 3);
  EXPECT_EQ(*q.TryPop(), 5);
  EXPECT_FALSE(q.TryPop().has_value());
}

TEST(BoundedQueue, RefusesWhenFullByBytes) {
  BoundedQueue<int> q(100, 1000);
  EXPECT_TRUE(q.TryPush(1, 600));
  EXPECT_FALSE(q.TryPush(2, 600));
  EXPECT_TRUE(q.TryPush(3, 400));
  EXPECT_EQ(q.bytes(), 1000u);
  q.TryPop();
  EXPECT_EQ(q.bytes(), 400u);
  // One item larger than the budget still fits into an empty queue, so a
  // single big message is never refused forever.
  BoundedQueue<int> r(100, 10);
  EXPECT_TRUE(r.TryPush(1, 50));
  EXPECT_FALSE(r.TryPush(2, 1));
}

TEST(BoundedQueue, LowPriorityItemsLeaveTheLastQuarterFree) {
  BoundedQueue<int> q(8, 800);
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(q.TryPush(i, 10, /*low_priority=*/true));
  EXPECT_FALSE(q.TryPush(6, 10, true));
  EXPECT_TRUE(q.TryPush(6, 10, false));
  EXPECT_TRUE(q.TryPush(7, 10, false));
  EXPECT_FALSE(q.TryPush(8, 10, false));
  BoundedQueue<int> b(100, 400);
  EXPECT_TRUE(b.TryPush(1, 250, true));
  EXPECT_FALSE(b.TryPush(2, 100, true));  // 350 > 300
  EXPECT_TRUE(b.TryPush(2, 100, false));  // 350 <= 400
}

TEST(BoundedQueue, LowPriorityItemsReachAWaitingConsumerAtItsTimeoutAtTheLatest) {
  // A low-priority push does not wake the consumer; the item is still found
  // when the consumer's wait ends, in order with what follows.
  BoundedQueue<int> q(100);
  std::optional<int> got;
  std::thread consumer([&] { got = q.Pop(std::chrono::milliseconds(200)); });
  q.TryPush(1, 0, /*low_priority=*/true);
  consumer.join();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, 1);
  q.TryPush(2, 0, true);
  q.TryPush(3);
  EXPECT_EQ(*q.Pop(std::chrono::seconds(1)), 2);
  EXPECT_EQ(*q.Pop(std::chrono::seconds(1)), 3);
}

TEST(BoundedQueue, HighPriorityPushWakesAWaitingConsumerAndLowPriorityItemsComeFirst) {
  // The daemon's egress queue: bearings (low priority, no wake-up) then a
  // pose. The pose's push must wake the consumer long before its timeout,
  // and nothing is lost or reordered.
  BoundedQueue<int> q(100);
  std::optional<int> first;
  std::chrono::steady_clock::duration waited{};
  std::atomic<bool> waiting{false};
  std::thread consumer([&] {
    waiting = true;
    const auto t0 = std::chrono::steady_clock::now();
    first = q.Pop(std::chrono::seconds(30));
    waited = std::chrono::steady_clock::now() - t0;
  });
  while (!waiting) std::this_thread::yield();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // let it block in Pop
  EXPECT_TRUE(q.TryPush(1, 0, /*low_priority=*/true));
  EXPECT_TRUE(q.TryPush(2, 0, /*low_priority=*/true));
  EXPECT_TRUE(q.TryPush(3));
  consumer.join();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(*first, 1);
  // Not a timing bar: the consumer waits up to 30 s, so only a missing wake
  // (a timeout) can exceed 10 s, on any machine.
  EXPECT_LT(waited, std::chrono::seconds(10));
  EXPECT_EQ(*q.TryPop(), 2);
  EXPECT_EQ(*q.TryPop(), 3);
  EXPECT_FALSE(q.TryPop().has_value());
}

TEST(BoundedQueue, PopTimesOutAndWakesOnPush) {
  BoundedQueue<int> q(2);
  EXPECT_FALSE(q.Pop(std::chrono::milliseconds(10)).has_value());
  std::thread producer([&q] { q.TryPush(7); });
  auto v = q.Pop(std::chrono::seconds(5));
  producer.join();
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(*v, 7);
}

TEST(ReorderBuffer, ReleasesInTimeOrderWithStableTies) {
  ReorderBuffer<std::string> b(10);
  b.Insert(30, "c");
  b.Insert(10, "a1");
  b.Insert(20, "b");
  b.Insert(10, "a2");
  std::vector<std::pair<int64_t, std::string>> out;
  b.PopUntil(20, &out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].second, "a1");
  EXPECT_EQ(out[1].second, "a2");
  EXPECT_EQ(out[2].second, "b");
  EXPECT_EQ(b.size(), 1u);
  out.clear();
  b.PopAll(&out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].first, 30);
}

TEST(ReorderBuffer, OverflowReleasesOldestAndEraseAfterDropsNewest) {
  ReorderBuffer<int> b(2);
  b.Insert(3, 3);
  b.Insert(1, 1);
  b.Insert(2, 2);
  std::vector<std::pair<int64_t, int>> out;
  EXPECT_EQ(b.PopOverflow(&out), 1u);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].second, 1);
  b.Insert(100, 100);
  EXPECT_EQ(b.EraseAfter(50), 1u);
  EXPECT_EQ(b.size(), 2u);
}

TEST(Counters, CountsAndBoundsNames) {
  Counters c(3);
  c.Add("a");
  c.Add("a", 4);
  c.Add("b");
  c.Add("c");
  c.Add("d");  // beyond the bound: lands in the overflow entry
  c.Add("e", 2);
  EXPECT_EQ(c.Get("a"), 5u);
  EXPECT_EQ(c.Get("d"), 0u);
  EXPECT_EQ(c.Get("other/overflow"), 3u);
  c.Set("a", 1);
  EXPECT_EQ(c.Snapshot().at("a"), 1u);
}

TEST(RejectLog, RateLimitsPerReason) {
  RejectLog log(3600.0);
  EXPECT_TRUE(log.Log("x/y", "first"));
  EXPECT_FALSE(log.Log("x/y", "second"));
  EXPECT_TRUE(log.Log("x/z", "another reason"));
  RejectLog always(0.0);
  EXPECT_TRUE(always.Log("x/y", "1"));
  EXPECT_TRUE(always.Log("x/y", "2"));
}

}  // namespace
}  // namespace viwid::daemon
