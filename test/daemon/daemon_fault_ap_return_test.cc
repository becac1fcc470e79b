// An AP that is mapped, then not heard for an hour of sensor data, then heard
// again: the robot drives 90 s of a simulated run (three APs get a
// position), parks for an hour with no AP in sight (odometry at 1 Hz, to keep
// the test fast), then drives the rest of the run (its times shifted by the
// hour). The daemon keeps publishing poses through the hour with a bounded
// window, the AP leaves the window (dormant) with its position kept, and on
// its return it is the same AP re-activated near its old position, not one
// mapped anew; the poses after the return beat odometry.
#include <cmath>

#include <gtest/gtest.h>

#include "fault_helpers.h"

namespace viwid::daemon::testing {
namespace {

constexpr int64_t kS = 1'000'000'000;
constexpr int64_t kHour = 3600 * kS;

int64_t TimeOf(const v1::Envelope& e) {
  return e.has_odometry() ? e.odometry().timestamp_ns() : e.bearing().timestamp_ns();
}

void Shift(v1::Envelope* e, int64_t dt) {
  if (e->has_odometry()) {
    e->mutable_odometry()->set_timestamp_ns(e->odometry().timestamp_ns() + dt);
  } else {
    e->mutable_bearing()->set_timestamp_ns(e->bearing().timestamp_ns() + dt);
  }
}

const v1::ApEstimate* Find(const v1::ApMap& map, const std::string& id) {
  for (const auto& ap : map.aps()) {
    if (ap.ap_mac() == id) return &ap;
  }
  return nullptr;
}

TEST(DaemonFaultApReturn, AnApGoneForAnHourBecomesDormantAndIsReusedWhenItReturns) {
  FeedOptions fo;
  fo.duration_s = 120;
  fo.seed = 1;
  fo.bearing_error_scale = 0.3;
  fo.odometry_drift_scale = 3.0;  // enough drift that WiFi has something to correct
  const Feed feed = MakeFeed(fo);
  const int64_t t_first = TimeOf(feed.envelopes.front());
  const int64_t t_park = t_first + 90 * kS;

  std::vector<v1::Envelope> before, parked, after;
  const v1::Envelope* last_odometry = nullptr;
  for (const auto& e : feed.envelopes) {
    if (TimeOf(e) <= t_park) {
      before.push_back(e);
      if (e.has_odometry()) last_odometry = &e;
    } else {
      after.push_back(e);
      Shift(&after.back(), kHour);
    }
  }
  ASSERT_NE(last_odometry, nullptr);
  const int64_t t_stop = last_odometry->odometry().timestamp_ns();
  for (int64_t t = t_stop + kS; t < t_stop + kHour; t += kS) {
    v1::Envelope e = *last_odometry;  // standing still: the same odometry pose
    e.mutable_odometry()->set_timestamp_ns(t);
    e.mutable_odometry()->clear_increment_covariance();
    parked.push_back(e);
  }

  DaemonProcess d;
  d.SetConfig(FaultConfigText(feed));
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  Session session(&d);
  ASSERT_TRUE(session.live());

  ASSERT_TRUE(session.Replay(before));
  auto s = WaitForStatus(
      &d, [&](const v1::Status& st) { return st.last_sensor_time_ns() == t_stop; },
      std::chrono::seconds(5));
  ASSERT_TRUE(s.has_value());
  std::optional<v1::ApMap> map;
  const auto mapped = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  do {
    map = d.GetMap();
  } while ((!map || map->timestamp_ns() < t_stop) && std::chrono::steady_clock::now() < mapped);
  ASSERT_TRUE(map.has_value());
  ASSERT_GE(CountPositioned(*map), 1) << map->DebugString();
  const v1::ApEstimate mapped_ap = [&] {
    for (const auto& ap : map->aps()) {
      if (ap.state() == v1::AP_STATE_ACTIVE) return ap;
    }
    return v1::ApEstimate();
  }();
  ASSERT_FALSE(mapped_ap.ap_mac().empty()) << map->DebugString();
  const v1::Status before_gap = *s;

  // The hour: poses keep coming, the window stays bounded, the AP goes dormant.
  ASSERT_TRUE(session.Replay(parked));
  s = WaitForStatus(
      &d,
      [&](const v1::Status& st) {
        return st.last_sensor_time_ns() == parked.back().odometry().timestamp_ns();
      },
      std::chrono::seconds(5));
  ASSERT_TRUE(s.has_value());
  std::cout << "before the hour: window " << before_gap.window_keyframes() << " keyframes, "
            << MapValue(before_gap.counters(), "estimator/residual_blocks")
            << " residual blocks; after it: " << s->window_keyframes() << " keyframes, "
            << s->window_span_s() << " s, " << MapValue(s->counters(), "estimator/residual_blocks")
            << " residual blocks, heap "
            << MapValue(s->counters(), "process/heap_in_use_bytes") / 1e6 << " MB (before "
            << MapValue(before_gap.counters(), "process/heap_in_use_bytes") / 1e6 << " MB)"
            << std::endl;
  EXPECT_LE(s->window_span_s(), 20.0 + 1.0);  // estimator.window_s
  EXPECT_LE(s->window_keyframes(), before_gap.window_keyframes() + 5);
  EXPECT_LE(MapValue(s->counters(), "estimator/residual_blocks"),
            MapValue(before_gap.counters(), "estimator/residual_blocks") + 50);
  EXPECT_EQ(s->num_aps_active(), 0u);
  do {
    map = d.GetMap();
  } while (map && map->timestamp_ns() < parked.back().odometry().timestamp_ns() &&
           std::chrono::steady_clock::now() < mapped + std::chrono::seconds(10));
  ASSERT_TRUE(map.has_value());
  const v1::ApEstimate* dormant_entry = Find(*map, mapped_ap.ap_mac());
  ASSERT_NE(dormant_entry, nullptr);
  const v1::ApEstimate dormant = *dormant_entry;
  EXPECT_EQ(dormant.state(), v1::AP_STATE_DORMANT);
  EXPECT_EQ(dormant.first_seen_ns(), mapped_ap.first_seen_ns());
  const int positioned_in_the_hour = CountPositioned(*map);

  // Back: the same AP, active again near where it was.
  const size_t poses_before_return = session.poses().size();
  ASSERT_TRUE(session.Replay(after));
  do {
    map = d.GetMap();
  } while (map && map->timestamp_ns() < after.back().odometry().timestamp_ns() &&
           std::chrono::steady_clock::now() < mapped + std::chrono::seconds(15));
  ASSERT_TRUE(map.has_value());
  const v1::ApEstimate* back = Find(*map, mapped_ap.ap_mac());
  ASSERT_NE(back, nullptr);
  EXPECT_EQ(back->state(), v1::AP_STATE_ACTIVE) << back->DebugString();
  EXPECT_EQ(back->first_seen_ns(), mapped_ap.first_seen_ns()) << "mapped anew";
  EXPECT_GT(back->observation_count(), mapped_ap.observation_count());
  EXPECT_GT(back->last_seen_ns(), t_stop + kHour);
  const double moved = std::hypot(back->position().x() - dormant.position().x(),
                                  back->position().y() - dormant.position().y());
  std::cout << "AP " << back->ap_mac() << " moved " << moved << " m over its absence" << std::endl;
  EXPECT_LT(moved, 1.0);
  EXPECT_GE(CountPositioned(*map), positioned_in_the_hour);

  // Poses after the return against the truth and odometry (both shifted).
  std::map<int64_t, Eigen::Isometry3d> estimate, truth, odometry;
  for (size_t i = poses_before_return; i < session.poses().size(); ++i) {
    const auto& p = session.poses()[i];
    const int64_t t = p.timestamp_ns() - kHour;
    if (!feed.truth.count(t)) continue;
    estimate[t] = PosesByTime({p}).begin()->second;
    truth[t] = feed.truth.at(t);
    odometry[t] = feed.odometry.at(t);
  }
  const XyErrors est = CompareXy(estimate, truth);
  const XyErrors odo = CompareXy(odometry, truth);
  std::cout << "after the return: XY error median " << est.median << " m, p90 " << est.p90
            << " m; odometry median " << odo.median << " m, p90 " << odo.p90 << " m (" << est.count
            << " poses)" << std::endl;
  EXPECT_GT(est.count, 500u);
  EXPECT_LT(est.median, odo.median);
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0) << d.Log();
}

}  // namespace
}  // namespace viwid::daemon::testing
