// Untrusted input against the real daemon: random bytes, truncated and
// oversized messages, NaNs, wrong dimensions, bad quaternions, timestamps from
// the past and the far future, output payloads, multipart messages, garbage
// control requests. Every one is rejected with its reason counted, and the
// daemon still answers correctly afterwards.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "daemon_harness.h"

namespace viwid::daemon::testing {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kT0 = 1'700'000'000'000'000'000;

v1::Envelope CsiAt(int64_t t_ns, int rx_in_data) {
  v1::Envelope e;
  auto* c = e.mutable_csi();
  c->set_timestamp_ns(t_ns);
  c->set_transmitter_mac("02:00:00:00:00:01");
  c->set_channel(36);
  c->set_bandwidth(v1::BANDWIDTH_20MHZ);
  c->set_subcarrier_table(v1::SUBCARRIER_TABLE_VHT20_DATA);
  c->set_num_rx(4);
  c->set_num_tx(1);
  for (int i = 0; i < 52 * rx_in_data; ++i) {
    c->add_csi(1.0f + 0.01f * i);
    c->add_csi(0.5f);
  }
  c->set_rssi_dbm(-50);
  return e;
}

TEST(DaemonBadInput, EveryKindIsRejectedByReasonAndTheDaemonStaysCorrect) {
  DaemonProcess d;
  d.SetConfig("limits { max_message_bytes: 65536 }\n");
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  Producer p(d.context(), d.input_endpoint());
  Subscriber sub(d.context(), d.publish_endpoint(), {"pose", "status"});
  ASSERT_TRUE(WaitForTopic(&sub, "status", std::chrono::seconds(5)));

  int64_t t = kT0;
  for (int i = 0; i < 10; ++i, t += 10 * kMs) ASSERT_TRUE(p.Send(OdometryAt(t, 0.01 * i, 0, 0)));

  // Random bytes: whatever they parse as, none may be accepted.
  std::mt19937 rng(42);
  const int kRandom = 300;
  for (int i = 0; i < kRandom; ++i) {
    std::string bytes(1 + rng() % 400, '\0');
    for (auto& ch : bytes) ch = static_cast<char>(rng());
    ASSERT_TRUE(p.SendRaw(bytes));
  }
  // Truncated: a valid CSI packet cut inside its channel values.
  const std::string csi = CsiAt(t, 4).SerializeAsString();
  ASSERT_TRUE(p.SendRaw(csi.substr(0, csi.size() / 2)));
  // Oversized (above max_message_bytes, below the hard socket limit).
  ASSERT_TRUE(p.SendRaw(std::string(100000, 'x')));
  // An empty message is an envelope with no payload.
  ASSERT_TRUE(p.SendRaw(""));
  // Multipart.
  ASSERT_TRUE(p.SendMultipart({OdometryAt(t, 0, 0, 0).SerializeAsString(), "extra"}));
  // NaNs.
  v1::Envelope nan_odo = OdometryAt(t, 0, 0, 0);
  nan_odo.mutable_odometry()->mutable_pose()->mutable_position()->set_y(NAN);
  ASSERT_TRUE(p.Send(nan_odo));
  ASSERT_TRUE(p.Send(BearingAt(t, "02:00:00:00:00:01", NAN)));
  v1::Envelope nan_csi = CsiAt(t, 4);
  nan_csi.mutable_csi()->set_csi(7, NAN);
  ASSERT_TRUE(p.Send(nan_csi));
  // Wrong dimensions: 3 antennas of data for num_rx = 4.
  ASSERT_TRUE(p.Send(CsiAt(t, 3)));
  // Not a unit quaternion.
  v1::Envelope bad_q = OdometryAt(t + kMs, 0, 0, 0);
  bad_q.mutable_odometry()->mutable_pose()->mutable_orientation()->set_x(0.7);
  ASSERT_TRUE(p.Send(bad_q));
  // Timestamps: invalid, from the past, far in the future.
  ASSERT_TRUE(p.Send(OdometryAt(-5, 0, 0, 0)));
  ASSERT_TRUE(p.Send(OdometryAt(kT0 - 5000 * kMs, 0, 0, 0)));
  ASSERT_TRUE(p.Send(OdometryAt(t + 3600'000 * kMs, 0, 0, 0)));
  ASSERT_TRUE(p.Send(BearingAt(kT0 - 5000 * kMs, "02:00:00:00:00:01", 0.3)));
  ASSERT_TRUE(p.Send(BearingAt(t + 3600'000 * kMs, "02:00:00:00:00:01", 0.3)));
  // An output message sent to the input.
  v1::Envelope pose;
  pose.mutable_pose()->set_timestamp_ns(t);
  ASSERT_TRUE(p.Send(pose));
  // Garbage on the control socket gets an error reply, not silence.
  {
    zmq::socket_t req(d.context(), zmq::socket_type::req);
    req.set(zmq::sockopt::linger, 0);
    req.set(zmq::sockopt::rcvtimeo, 3000);
    req.connect(d.control_endpoint());
    ASSERT_TRUE(req.send(zmq::buffer(std::string("\xff\xff\xff\xff garbage"))));
    zmq::message_t reply_msg;
    ASSERT_TRUE(req.recv(reply_msg));
    v1::Reply reply;
    ASSERT_TRUE(reply.ParseFromArray(reply_msg.data(), static_cast<int>(reply_msg.size())));
    EXPECT_FALSE(reply.ok());
    EXPECT_FALSE(reply.error().empty());
  }

  const int kNamed = 15;  // the named bad inputs above, after the random ones
  auto s = WaitForStatus(
      &d,
      [&](const v1::Status& st) {
        uint64_t rejected = 0;
        for (const auto& [k, v] : st.rejected()) {
          if (k.rfind("control/", 0) != 0) rejected += v;
        }
        return rejected >= static_cast<uint64_t>(kRandom + kNamed);
      },
      std::chrono::seconds(10));
  ASSERT_TRUE(s.has_value());
  const auto& r = s->rejected();
  uint64_t total = 0;
  for (const auto& [k, v] : r) {
    if (k.rfind("control/", 0) != 0) total += v;
  }
  EXPECT_EQ(total, static_cast<uint64_t>(kRandom + kNamed)) << s->DebugString();
  EXPECT_GE(MapValue(r, "envelope/parse_error"), 1u);
  EXPECT_EQ(MapValue(r, "envelope/too_large"), 1u);
  EXPECT_GE(MapValue(r, "envelope/missing_field"), 1u);
  EXPECT_EQ(MapValue(r, "envelope/multipart"), 1u);
  EXPECT_EQ(MapValue(r, "odometry/non_finite"), 1u);
  EXPECT_EQ(MapValue(r, "bearing/non_finite"), 1u);
  EXPECT_EQ(MapValue(r, "csi/non_finite"), 1u);
  EXPECT_EQ(MapValue(r, "csi/bad_dimensions"), 1u);
  EXPECT_EQ(MapValue(r, "odometry/non_unit_quaternion"), 1u);
  EXPECT_EQ(MapValue(r, "odometry/bad_timestamp"), 1u);
  EXPECT_EQ(MapValue(r, "odometry/late"), 1u);
  EXPECT_EQ(MapValue(r, "odometry/far_future"), 1u);
  EXPECT_EQ(MapValue(r, "bearing/late"), 1u);
  EXPECT_EQ(MapValue(r, "bearing/far_future"), 1u);
  EXPECT_EQ(MapValue(r, "pose/output_payload"), 1u);
  EXPECT_EQ(MapValue(r, "control/parse_error"), 1u);
  // 10 good + 2 whose fields are valid but whose times are not (counted as received, then late).
  EXPECT_EQ(MapValue(s->received(), "odometry"), 12u);
  EXPECT_EQ(MapValue(s->received(), "csi"), 0u);

  // Still correct: every good odometry gets its pose. (Poses of the first
  // ten may still be on their way: status does not wait for the estimator.)
  int received = 0;
  const int64_t first_new = t + 10 * kMs;
  for (int i = 0; i < 50; ++i) {
    t += 10 * kMs;
    ASSERT_TRUE(p.Send(OdometryAt(t, 0.1 + 0.01 * i, 0, 0)));
  }
  int64_t last_t = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (received < 50 && std::chrono::steady_clock::now() < deadline) {
    auto m = sub.Receive(std::chrono::milliseconds(200));
    if (!m || m->first != "pose") continue;
    v1::PoseEstimate pe;
    ASSERT_TRUE(pe.ParseFromString(m->second));
    EXPECT_GT(pe.timestamp_ns(), last_t);
    last_t = pe.timestamp_ns();
    if (pe.timestamp_ns() < first_new) continue;
    EXPECT_TRUE(std::isfinite(pe.pose().position().x()));
    ++received;
  }
  EXPECT_EQ(received, 50);
  EXPECT_EQ(last_t, t);
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0) << d.Log();
}

}  // namespace
}  // namespace viwid::daemon::testing
