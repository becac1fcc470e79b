#include "viwid/csi/frontend.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace viwid::csi {
namespace {

using testing::AbsDiffDeg;
using testing::Rad;

class FrontendTest : public ::testing::Test {
 protected:
  CsiPacket Packet(int64_t t_ns, double az = 0.7, double rssi = -50.0) {
    CsiPacket p = simulator_.Packet(array_, testing::SinglePath(az), 30.0, t_ns, rng_);
    p.rssi_dbm = rssi;
    return p;
  }
  ArrayGeometry array_ = ArrayGeometry::Square19mm();
  sim::ChannelSimulator simulator_{sim::RadioConfig{}, sim::Impairments{}};
  std::mt19937_64 rng_{4};
};

TEST_F(FrontendTest, RssiFilterDropsAndCounts) {
  Frontend f(FrontendOptions{}, array_);  // default -65 dBm
  EXPECT_EQ(f.AddPacket(Packet(1000, 0.7, -70.0)).result, PacketResult::kLowRssi);
  EXPECT_EQ(f.AddPacket(Packet(2000, 0.7, -64.0)).result, PacketResult::kAccepted);
  EXPECT_EQ(f.counters().count(PacketResult::kLowRssi), 1u);
  EXPECT_EQ(f.num_transmitters(), 1u);
}

TEST_F(FrontendTest, EmitsAtTheConfiguredRatePerTransmitter) {
  FrontendOptions o;
  o.emit_rate_hz = 10.0;
  o.min_window_packets = 3;
  Frontend f(o, array_);
  int bearings = 0;
  for (int i = 0; i < 100; ++i) {  // 1 s at 100 packets/s
    const AddResult r = f.AddPacket(Packet(1'000'000'000LL + i * 10'000'000LL));
    ASSERT_EQ(r.result, PacketResult::kAccepted);
    if (r.bearing) {
      ++bearings;
      EXPECT_LT(AbsDiffDeg(r.bearing->azimuth_rad, 0.7), 1.0);
      EXPECT_GE(r.bearing->packet_count, 3);
      EXPECT_GT(r.bearing->quality, 0.9);
      EXPECT_FALSE(r.bearing->front_back_ambiguous);
      EXPECT_NEAR(r.bearing->rssi_dbm, -50.0, 1e-9);
    }
    if (i < 2) {
      EXPECT_FALSE(r.bearing) << "fewer than min_window_packets";
    }
  }
  EXPECT_EQ(bearings, 10);
  EXPECT_EQ(f.counters().bearings, 10u);
}

TEST_F(FrontendTest, WindowBoundedInTimeAndPackets) {
  FrontendOptions o;
  o.emit_rate_hz = 0.0;  // every packet
  o.window_s = 0.5;
  o.max_window_packets = 20;
  Frontend f(o, array_);
  std::optional<Bearing> last;
  for (int i = 0; i < 100; ++i)
    last = f.AddPacket(Packet(1'000'000'000LL + i * 10'000'000LL)).bearing;
  ASSERT_TRUE(last);
  EXPECT_EQ(last->packet_count, 20);  // the packet bound
  o.max_window_packets = 1000;
  Frontend g(o, array_);
  for (int i = 0; i < 100; ++i)
    last = g.AddPacket(Packet(1'000'000'000LL + i * 10'000'000LL)).bearing;
  ASSERT_TRUE(last);
  EXPECT_EQ(last->packet_count, 50);  // 0.5 s at 100 packets/s
}

TEST_F(FrontendTest, TimestampRule) {
  for (const TimestampRule rule : {TimestampRule::kWindowCenter, TimestampRule::kLastPacket}) {
    FrontendOptions o;
    o.emit_rate_hz = 0.0;
    o.timestamp = rule;
    Frontend f(o, array_);
    std::optional<Bearing> b;
    for (int i = 0; i < 80; ++i)
      b = f.AddPacket(Packet(2'000'000'000LL + i * 10'000'000LL)).bearing;
    ASSERT_TRUE(b);
    const int64_t last = 2'000'000'000LL + 79 * 10'000'000LL;
    const int64_t first = last - 49 * 10'000'000LL;  // 50 packets in the 0.5 s window
    EXPECT_EQ(b->t_ns, rule == TimestampRule::kLastPacket ? last : first + (last - first) / 2);
  }
}

TEST_F(FrontendTest, ChannelChangeResetsTheWindow) {
  FrontendOptions o;
  o.emit_rate_hz = 0.0;
  o.min_window_packets = 1;
  Frontend f(o, array_);
  for (int i = 0; i < 10; ++i) f.AddPacket(Packet(1000 + i * 1'000'000LL));
  CsiPacket p = Packet(100'000'000);
  p.channel = 58;  // 5290 MHz
  const AddResult r = f.AddPacket(p);
  ASSERT_TRUE(r.bearing);
  EXPECT_EQ(r.bearing->packet_count, 1);
  EXPECT_EQ(f.counters().window_resets, 1u);
}

TEST_F(FrontendTest, LinearArrayFlagsAmbiguity) {
  const ArrayGeometry linear = *ArrayGeometry::UniformLinearHalfWavelength(4, 42);
  FrontendOptions o = testing::OnDemand();
  Frontend f(o, linear);
  f.AddPacket(simulator_.Packet(linear, testing::SinglePath(Rad(30)), 30.0, 1000, rng_));
  const auto b = f.EstimateNow(simulator_.radio().transmitter);
  ASSERT_TRUE(b);
  EXPECT_TRUE(b->front_back_ambiguous);
  EXPECT_LT(AbsDiffDeg(b->azimuth_rad, Rad(30)), 0.5);
}

TEST_F(FrontendTest, EstimateNowAndReset) {
  Frontend f(testing::OnDemand(), array_);
  EXPECT_FALSE(f.EstimateNow("nobody"));
  f.AddPacket(Packet(1000));
  EXPECT_TRUE(f.EstimateNow(simulator_.radio().transmitter));
  f.Reset();
  EXPECT_EQ(f.num_transmitters(), 0u);
  EXPECT_FALSE(f.EstimateNow(simulator_.radio().transmitter));
}

TEST_F(FrontendTest, RecomputationKeepsTheSumExact) {
  // recompute_every = 1 against a huge interval: the same bearing.
  FrontendOptions a = testing::OnDemand(), b = testing::OnDemand();
  a.recompute_every = 1;
  b.recompute_every = 1'000'000;
  a.max_window_packets = b.max_window_packets = 16;
  Frontend fa(a, array_), fb(b, array_);
  for (int i = 0; i < 200; ++i) {
    const CsiPacket p = Packet(1000 + i * 1'000'000LL, 0.2 + 0.001 * i);
    fa.AddPacket(p);
    fb.AddPacket(p);
  }
  const auto ba = fa.EstimateNow(simulator_.radio().transmitter);
  const auto bb = fb.EstimateNow(simulator_.radio().transmitter);
  ASSERT_TRUE(ba && bb);
  EXPECT_LT(AbsDiffDeg(ba->azimuth_rad, bb->azimuth_rad), 1e-6);
}

TEST_F(FrontendTest, AStrongPacketLeavesNoRoundOffBehind) {
  // One packet 240 dB above the others, then 8 normal ones push it out of
  // the 8-packet window: the bearing is that of the 8 alone. Only the
  // dominance rule may recompute the sum here.
  FrontendOptions o = testing::OnDemand();
  o.max_window_packets = 8;
  o.recompute_every = 1'000'000;
  Frontend f(o, array_), clean(o, array_);
  CsiPacket strong = Packet(1000, -1.5);
  for (std::complex<float>& v : strong.h) v *= 1e12f;
  ASSERT_EQ(f.AddPacket(strong).result, PacketResult::kAccepted);
  for (int i = 1; i <= 8; ++i) {
    const CsiPacket p = Packet(1000 + i * 1'000'000LL);
    ASSERT_EQ(f.AddPacket(p).result, PacketResult::kAccepted);
    ASSERT_EQ(clean.AddPacket(p).result, PacketResult::kAccepted);
  }
  const auto b = f.EstimateNow(simulator_.radio().transmitter);
  const auto c = clean.EstimateNow(simulator_.radio().transmitter);
  ASSERT_TRUE(b && c);
  EXPECT_EQ(b->packet_count, 8);
  EXPECT_LT(AbsDiffDeg(b->azimuth_rad, c->azimuth_rad), 1e-6);
  EXPECT_NEAR(b->quality, c->quality, 1e-9);
}

TEST_F(FrontendTest, MultipleTxStreams) {
  sim::RadioConfig radio;
  radio.num_tx = 2;
  const sim::ChannelSimulator two(radio, sim::Impairments{});
  Frontend f(testing::OnDemand(), array_);
  ASSERT_EQ(f.AddPacket(two.Packet(array_, testing::SinglePath(-2.0), 40.0, 1000, rng_)).result,
            PacketResult::kAccepted);
  const auto b = f.EstimateNow(radio.transmitter);
  ASSERT_TRUE(b);
  EXPECT_LT(AbsDiffDeg(b->azimuth_rad, -2.0), 0.5);
}

TEST(FrontendOptions, ValidationAndConstructorRejection) {
  EXPECT_EQ(ValidateFrontendOptions(FrontendOptions{}), "");
  FrontendOptions o;
  o.window_s = 0.0;
  EXPECT_NE(ValidateFrontendOptions(o), "");
  EXPECT_THROW(Frontend(o, ArrayGeometry::Square19mm()), std::invalid_argument);
  o = FrontendOptions{};
  o.min_window_packets = 500;
  EXPECT_NE(ValidateFrontendOptions(o), "");
  o = FrontendOptions{};
  o.estimator.grid_step_rad = -1;
  EXPECT_NE(ValidateFrontendOptions(o), "");
  o.estimator.grid_step_rad = 1e-9;  // a grid of 6e9 steering vectors
  EXPECT_NE(ValidateFrontendOptions(o), "");
  o = FrontendOptions{};
  o.max_window_packets = 1 << 30;
  EXPECT_NE(ValidateFrontendOptions(o), "");
}

}  // namespace
}  // namespace viwid::csi
