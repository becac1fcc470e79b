// An AP-identity flood against the real viwidd: the office run (fault
// helpers) twice, once as it is and once with 10⁴ bearings from random AP
// identities between its messages — 300 of them before its first bearing, so
// every real AP arrives at a full table. The flood's entries are evicted
// (counted in Status), none is refused, the table stays at its bound, the
// AP the run places is placed, and the map and the poses are those of the
// quiet run.
#include <cstdio>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "fault_helpers.h"

namespace viwid::daemon::testing {
namespace {

constexpr int kFloodIds = 10000;
constexpr int kFloodAhead = 300;  // before the first real bearing

int64_t TimeOf(const v1::Envelope& e) {
  return e.has_odometry() ? e.odometry().timestamp_ns() : e.bearing().timestamp_ns();
}

struct Outcome {
  v1::Status status;
  v1::ApMap map;
  std::map<int64_t, Eigen::Isometry3d> poses;
};

// Replays `envelopes` into a fresh daemon; the status and map once it has
// processed the last odometry sample.
void RunDaemon(const std::vector<v1::Envelope>& envelopes, Outcome* out) {
  DaemonProcess d;
  d.SetConfig(FaultConfigText(OfficeFeed()));
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  Session session(&d);
  ASSERT_TRUE(session.live());
  ASSERT_TRUE(session.Replay(envelopes));
  int64_t t_last = 0;
  for (const auto& e : envelopes) {
    if (e.has_odometry()) t_last = e.odometry().timestamp_ns();
  }
  const auto s = WaitForStatus(
      &d, [&](const v1::Status& st) { return st.last_sensor_time_ns() == t_last; },
      std::chrono::seconds(10));
  ASSERT_TRUE(s.has_value());
  std::optional<v1::ApMap> map;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  do {
    map = d.GetMap();
  } while ((!map || map->timestamp_ns() < t_last) && std::chrono::steady_clock::now() < until);
  ASSERT_TRUE(map.has_value());
  const auto after = WaitForStatus(
      &d, [](const v1::Status&) { return true; }, std::chrono::seconds(5));
  ASSERT_TRUE(after.has_value());
  out->status = *after;
  out->map = *map;
  out->poses = PosesByTime(session.poses());
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
}

TEST(DaemonFaultApFlood, AFloodOfApIdentitiesIsEvictedAndChangesNothing) {
  const std::vector<v1::Envelope>& quiet = OfficeFeed().envelopes;
  std::set<std::string> real_aps;
  for (const auto& e : quiet) {
    if (e.has_bearing()) real_aps.insert(e.bearing().ap_mac());
  }
  // The flood: each random identity's one bearing carries the sensor time of
  // the message before it (in order, never late).
  std::vector<v1::Envelope> flooded;
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> azimuth(-3.0, 3.0);
  // All of it sent 2 s before the end: the reorder buffer still holds the
  // messages after the last odometry sample when the run is compared.
  const int64_t flood_end = TimeOf(quiet.back()) - 2'000'000'000;
  size_t real_bearings = 0;
  for (const auto& e : quiet) real_bearings += e.has_bearing() && TimeOf(e) <= flood_end ? 1 : 0;
  size_t bearings_seen = 0;
  int sent = 0;
  auto flood = [&](int64_t t_ns, int n) {
    for (int i = 0; i < n && sent < kFloodIds; ++i, ++sent) {
      v1::Envelope f;
      for (const auto& e : quiet) {
        if (e.has_bearing()) {
          f = e;  // a valid bearing message to start from
          break;
        }
      }
      char id[32];
      std::snprintf(id, sizeof(id), "02:%010llx",
                    static_cast<unsigned long long>(rng() & 0xffffffffffULL));
      f.mutable_bearing()->set_ap_mac(id);
      f.mutable_bearing()->set_timestamp_ns(t_ns);
      f.mutable_bearing()->set_azimuth_rad(azimuth(rng));
      flooded.push_back(f);
    }
  };
  for (const auto& e : quiet) {
    if (e.has_bearing() && bearings_seen++ == 0) flood(TimeOf(e), kFloodAhead);
    flooded.push_back(e);
    if (bearings_seen > 0) {
      // The rest spread evenly over the real bearings.
      const int due = kFloodAhead + static_cast<int>(static_cast<int64_t>(kFloodIds - kFloodAhead) *
                                                     bearings_seen / real_bearings);
      flood(TimeOf(e), due - sent);
    }
  }
  ASSERT_EQ(sent, kFloodIds);

  Outcome calm, attacked;
  RunDaemon(quiet, &calm);
  if (HasFatalFailure()) return;
  RunDaemon(flooded, &attacked);
  if (HasFatalFailure()) return;

  EXPECT_EQ(MapValue(calm.status.counters(), "estimator/aps_evicted_total"), 0u);
  ASSERT_GE(CountPositioned(calm.map), 1) << "the quiet run must place an AP";
  // Every identity beyond the 256 slots cost one eviction. A real AP still
  // buffering that is not heard while more flood identities than there are
  // buffering slots arrive (~1.5 s of this flood) is evicted too and comes
  // back with its next bearing, counted again (losing what it had
  // buffered): measured 2 more (this run's APs go unheard for up to 7.9 and
  // 11.9 s); the map and the poses below still match the quiet run's.
  EXPECT_EQ(MapValue(attacked.status.rejected(), "bearing/too_many_aps"), 0u)
      << attacked.status.DebugString();
  const uint64_t evicted = MapValue(attacked.status.counters(), "estimator/aps_evicted_total");
  const uint64_t beyond = static_cast<uint64_t>(kFloodIds) + real_aps.size() - 256;
  EXPECT_GE(evicted, beyond);
  EXPECT_LE(evicted, beyond + 10);
  EXPECT_EQ(attacked.status.num_aps(), 256u);
  EXPECT_EQ(attacked.status.received().at("bearing"), calm.status.received().at("bearing") +
                                                          static_cast<uint64_t>(kFloodIds));

  int common = 0, placed = 0;
  for (const auto& ap : calm.map.aps()) {
    // A real AP still buffering when the map is taken may be out of the
    // table just then: evicted while unheard, back with its next bearing
    // (above; docs/daemon.md). One with a position is never evicted.
    if (ap.state() == v1::AP_STATE_BUFFERING) continue;
    ++placed;
    const v1::ApEstimate* same = nullptr;
    for (const auto& a : attacked.map.aps()) {
      if (a.ap_mac() == ap.ap_mac()) same = &a;
    }
    ASSERT_NE(same, nullptr) << ap.ap_mac();
    EXPECT_EQ(same->state(), ap.state()) << ap.ap_mac();
  }
  EXPECT_LT(MaxXyDifference(calm.map, attacked.map, &common), 1e-6);
  EXPECT_GE(common, placed);
  EXPECT_LE(common, static_cast<int>(real_aps.size()));
  ASSERT_EQ(attacked.poses.size(), calm.poses.size());
  double worst_m = 0.0;
  for (const auto& [t, pose] : calm.poses) {
    const auto it = attacked.poses.find(t);
    ASSERT_NE(it, attacked.poses.end()) << t;
    worst_m = std::max(worst_m, (it->second.translation() - pose.translation()).head<2>().norm());
  }
  std::printf("flood through viwidd: %zu real APs, %llu evictions (%llu beyond the table), worst "
              "pose difference %.3g m\n",
              real_aps.size(), static_cast<unsigned long long>(evicted),
              static_cast<unsigned long long>(beyond), worst_m);
  EXPECT_LT(worst_m, 1e-6);
}

}  // namespace
}  // namespace viwid::daemon::testing
