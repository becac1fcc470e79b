// Load and slow peers: a subscriber that never reads does not slow the daemon;
// a producer flooding at 10x the nominal rate, and then as fast as it can, gets
// its drops counted while odometry keeps its poses, latency stays bounded and
// memory too; control requests are answered while the estimator is busy.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "daemon_harness.h"
#include "sim_feed.h"
#include "viwid/io/map_file.h"

namespace viwid::daemon::testing {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kT0 = 1'700'000'000'000'000'000;

v1::Envelope Csi20(int64_t t_ns, int ap, uint32_t seed) {
  v1::Envelope e;
  auto* c = e.mutable_csi();
  c->set_timestamp_ns(t_ns);
  c->set_transmitter_mac("02:00:00:00:00:0" + std::to_string(ap));
  c->set_channel(36);
  c->set_bandwidth(v1::BANDWIDTH_20MHZ);
  c->set_subcarrier_table(v1::SUBCARRIER_TABLE_VHT20_DATA);
  c->set_num_rx(4);
  c->set_num_tx(1);
  // A plane wave from azimuth (ap * 1.3) rad on the 19 mm square, with a
  // per-packet common phase: a well-formed channel the frontend works on.
  const double h = 0.0095, k = 2 * M_PI / 0.0579, az = ap * 1.3, psi = 0.37 * seed;
  const double xs[4] = {h, -h, -h, h}, ys[4] = {h, h, -h, -h};
  for (int n = 0; n < 52; ++n) {
    for (int m = 0; m < 4; ++m) {
      const double ph = k * (xs[m] * std::cos(az) + ys[m] * std::sin(az)) + psi + 0.01 * n;
      c->add_csi(static_cast<float>(std::cos(ph)));
      c->add_csi(static_cast<float>(std::sin(ph)));
    }
  }
  c->set_rssi_dbm(-50);
  return e;
}

uint64_t SumWithPrefix(const google::protobuf::Map<std::string, uint64_t>& m,
                       const std::string& prefix) {
  uint64_t n = 0;
  for (const auto& [k, v] : m) {
    if (k.rfind(prefix, 0) == 0) n += v;
  }
  return n;
}

TEST(DaemonLoad, SubscriberThatNeverReadsDoesNotSlowTheDaemon) {
  FeedOptions fo;
  fo.duration_s = 30;
  fo.csi = true;
  const Feed feed = MakeFeed(fo);
  DaemonProcess d;
  // The default publish_hwm (1000): the stuck subscriber's share fills after
  // 1000 messages, the good one never gets near it.
  d.SetConfig(MatchingConfigText(feed.run));
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  // The stuck one: subscribes to everything, tiny buffers, never reads.
  Subscriber stuck(d.context(), d.publish_endpoint(), {""}, 1);
  stuck.socket().set(zmq::sockopt::rcvbuf, 4096);
  Subscriber good(d.context(), d.publish_endpoint(), {"pose", "status"});
  ASSERT_TRUE(WaitForTopic(&good, "status", std::chrono::seconds(5)));
  Producer producer(d.context(), d.input_endpoint());
  std::vector<v1::PoseEstimate> poses;
  ASSERT_TRUE(Replay(&producer, &good, feed.envelopes, 50, &poses));
  EXPECT_EQ(poses.size(), feed.num_odometry);
  auto s = d.Status();
  ASSERT_TRUE(s.has_value());
  // Nothing backed up inside the daemon: ZeroMQ dropped for the stuck one only.
  EXPECT_EQ(SumWithPrefix(s->dropped(), ""), 0u) << s->DebugString();
  EXPECT_GT(MapValue(s->counters(), "published/bearing"), 500u);
  // And the stuck one really fell behind: ZeroMQ dropped most for it.
  size_t stuck_got = 0;
  while (stuck.Receive(std::chrono::milliseconds(100))) ++stuck_got;
  uint64_t published = 0;
  for (const auto& [k, v] : s->counters()) {
    if (k.rfind("published/", 0) == 0) published += v;
  }
  std::cout << "stuck subscriber got " << stuck_got << " of " << published << std::endl;
  EXPECT_LT(stuck_got, published / 2);
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
}

TEST(DaemonLoad, FloodIsCountedWhileOdometryKeepsItsPosesAndMemoryStaysBounded) {
  DaemonProcess d;
  d.SetConfig("limits { queue_capacity: 256 }\n");
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  Subscriber good(d.context(), d.publish_endpoint(), {"pose", "status"});
  ASSERT_TRUE(WaitForTopic(&good, "status", std::chrono::seconds(5)));

  // Odometry at 100 Hz in real time from its own producer, for 3 s.
  const int kOdometry = 300;
  std::atomic<bool> odometry_done{false};
  std::thread odometry([&] {
    Producer p(d.context(), d.input_endpoint());
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kOdometry; ++i) {
      std::this_thread::sleep_until(start + std::chrono::milliseconds(10 * i));
      p.Send(OdometryAt(kT0 + i * 10 * kMs, 0.003 * i, 0, 0));
    }
    odometry_done = true;
  });
  // CSI from another producer: first 10x the nominal 4 x 100 packets/s
  // (4000/s, paced) for 1.5 s, then everything else as fast as possible.
  uint64_t csi_sent = 0;
  {
    Producer p(d.context(), d.input_endpoint(), 1000000);
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < 6000; ++i) {
      if (i % 40 == 0) std::this_thread::sleep_until(start + std::chrono::microseconds(250 * i));
      ASSERT_TRUE(p.Send(Csi20(kT0 + i * 250'000, i % 4, i)));
      ++csi_sent;
    }
    for (int i = 6000; i < 40000; ++i) {
      ASSERT_TRUE(p.Send(Csi20(kT0 + 1500 * kMs + (i - 6000) * 40'000, i % 4, i)));
      ++csi_sent;
    }
  }
  odometry.join();

  std::vector<int64_t> latencies;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (latencies.size() < kOdometry && std::chrono::steady_clock::now() < deadline) {
    auto m = good.Receive(std::chrono::milliseconds(100));
    if (!m || m->first != "pose") continue;
    v1::PoseEstimate pe;
    ASSERT_TRUE(pe.ParseFromString(m->second));
    latencies.push_back(pe.latency_ns());
  }
  auto s = WaitForStatus(
      &d,
      [&](const v1::Status& st) {
        return MapValue(st.received(), "csi") + SumWithPrefix(st.dropped(), "ingest_queue/csi") +
                   SumWithPrefix(st.rejected(), "envelope/") ==
               csi_sent;
      },
      std::chrono::seconds(10));
  ASSERT_TRUE(s.has_value());
  const uint64_t dropped_csi = MapValue(s->dropped(), "ingest_queue/csi");
  std::cout << "csi sent " << csi_sent << ", received " << MapValue(s->received(), "csi")
            << ", dropped " << dropped_csi << "; peak RSS " << s->peak_rss_bytes() / 1e6 << " MB"
            << std::endl;
  // Every message is accounted for; the burst overran the queue.
  EXPECT_EQ(MapValue(s->received(), "csi") + dropped_csi, csi_sent) << s->DebugString();
  EXPECT_GT(dropped_csi, 0u);
  // Odometry was never shed: one pose each.
  EXPECT_EQ(MapValue(s->received(), "odometry"), static_cast<uint64_t>(kOdometry));
  EXPECT_EQ(MapValue(s->dropped(), "ingest_queue/odometry"), 0u);
  ASSERT_EQ(latencies.size(), static_cast<size_t>(kOdometry));
  std::sort(latencies.begin(), latencies.end());
  std::cout << "pose latency under flood: median " << latencies[kOdometry / 2] / 1e6 << " ms, max "
            << latencies.back() / 1e6 << " ms" << std::endl;
  // Bounded (generous: a loaded 2-core CI machine), memory too.
  EXPECT_LT(latencies.back(), 1'000 * kMs);
  EXPECT_LT(s->peak_rss_bytes(), 256 << 20);
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
}

TEST(DaemonLoad, ControlIsAnsweredDuringHeavySolvesAndSigtermStillStopsInTime) {
  FeedOptions fo;
  fo.duration_s = 30;
  fo.bearing_error_scale = 0.3;
  const Feed feed = MakeFeed(fo);
  DaemonProcess d;
  // Heavy: a long window of dense keyframes, every bearing kept, many
  // iterations and a generous time budget; updates take far longer than the
  // data they cover, so the estimator is busy the whole time.
  d.SetConfig(MatchingConfigText(feed.run) +
              "estimator { window_s: 60 keyframe_interval_s: 0.1 keyframe_translation_m: 0.05 "
              "thin_bearings_per_keyframe: false max_iterations: 100 max_solve_time_s: 0.5 }\n");
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  // Everything at once, without waiting for poses: the ingest queue holds it.
  {
    Producer producer(d.context(), d.input_endpoint());
    for (const auto& e : feed.envelopes) ASSERT_TRUE(producer.Send(e));
  }
  int answered = 0, unanswered = 0, busy_errors = 0;
  double max_solve_ms = 0;
  uint64_t max_ingest_depth = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (int n = 1; std::chrono::steady_clock::now() < until; ++n) {
    v1::Request req;
    req.set_request_id(static_cast<uint64_t>(n));
    switch (n % 3) {
      case 0:
        req.mutable_status();
        break;
      case 1:
        req.mutable_get_map();
        break;
      default:
        req.mutable_save_map()->set_path("heavy.map");  // in the state directory
        break;
    }
    // The daemon promises a reply within about a second, busy or not.
    auto reply = d.Request(req, std::chrono::milliseconds(1500));
    if (!reply || reply->request_id() != static_cast<uint64_t>(n)) {
      ++unanswered;
      continue;
    }
    ++answered;
    if (!reply->ok()) {
      ++busy_errors;
      // Not run (the estimator was inside an update) or still running.
      EXPECT_NE(reply->error().find("estimator"), std::string::npos) << reply->error();
    }
    if (reply->has_status()) {
      max_solve_ms = std::max(max_solve_ms, reply->status().solve().max_ms());
      max_ingest_depth =
          std::max(max_ingest_depth, MapValue(reply->status().queue_depth(), "ingest"));
    }
  }
  std::cout << "control: " << answered << " answered (" << busy_errors << " 'busy' errors), "
            << unanswered << " unanswered; slowest update " << max_solve_ms
            << " ms; ingest queue up to " << max_ingest_depth << std::endl;
  EXPECT_GT(answered, 10);
  EXPECT_EQ(unanswered, 0);
  // The estimator really was busy: work was still queued while we asked.
  EXPECT_GT(max_ingest_depth, 0u);
  double seconds = 0;
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2), &seconds), 0) << d.Log();
  std::cout << "SIGTERM while busy: exited in " << seconds << " s" << std::endl;
  v1::MapFile file;
  EXPECT_TRUE(io::ReadMapFile(d.checkpoint_path(), &file, &error)) << error;
}

}  // namespace
}  // namespace viwid::daemon::testing
