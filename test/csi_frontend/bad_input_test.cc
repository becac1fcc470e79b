// Every kind of bad input is rejected with its reason and counted; nothing
// crashes.
#include <limits>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "test_util.h"
#include "viwid/csi/packet_check.h"

namespace viwid::csi {
namespace {

CsiPacket Good() {
  const sim::ChannelSimulator simulator(sim::RadioConfig{}, sim::Impairments{});
  std::mt19937_64 rng(1);
  CsiPacket p = simulator.Packet(ArrayGeometry::Square19mm(), testing::SinglePath(0.5), 30.0, 1000, rng);
  p.rssi_dbm = -40.0;
  return p;
}

PacketResult Submit(const CsiPacket& p) {
  Frontend f(testing::OnDemand(), ArrayGeometry::Square19mm());
  const PacketResult r = f.AddPacket(p).result;
  EXPECT_EQ(f.counters().count(r), 1u);
  EXPECT_EQ(f.counters().packets, 1u);
  return r;
}

TEST(BadInput, TheGoodPacketIsAccepted) { EXPECT_EQ(Submit(Good()), PacketResult::kAccepted); }

TEST(BadInput, WrongDimensions) {
  CsiPacket p = Good();
  p.num_rx = 3;  // the array has 4
  EXPECT_EQ(Submit(p), PacketResult::kBadDimensions);
  p = Good();
  p.num_tx = 0;
  EXPECT_EQ(Submit(p), PacketResult::kBadDimensions);
  p = Good();
  p.num_tx = 9;
  EXPECT_EQ(Submit(p), PacketResult::kBadDimensions);
  p = Good();
  p.h.pop_back();  // not a multiple of M * S
  EXPECT_EQ(Submit(p), PacketResult::kBadDimensions);
  p = Good();
  p.h.resize(p.h.size() - 4);  // one subcarrier fewer than the list
  EXPECT_EQ(Submit(p), PacketResult::kBadDimensions);
  p = Good();
  p.subcarriers.clear();
  p.h.resize(4 * 100);  // no list and no standard table of 100 tones
  EXPECT_EQ(Submit(p), PacketResult::kBadDimensions);
  p = Good();
  std::swap(p.subcarriers[3], p.subcarriers[4]);  // unsorted subcarrier list
  EXPECT_EQ(Submit(p), PacketResult::kBadDimensions);
  p = Good();
  p.subcarriers[1] = p.subcarriers[0];  // duplicate subcarrier
  EXPECT_EQ(Submit(p), PacketResult::kBadDimensions);
  p = Good();
  p.subcarriers.back() = 500;  // outside the 80 MHz FFT
  EXPECT_EQ(Submit(p), PacketResult::kBadDimensions);
}

TEST(BadInput, EmptyAndAllZero) {
  CsiPacket p = Good();
  p.h.clear();
  EXPECT_EQ(Submit(p), PacketResult::kEmpty);
  p = Good();
  for (auto& v : p.h) v = 0.0f;
  EXPECT_EQ(Submit(p), PacketResult::kAllZero);
}

TEST(BadInput, NonFinite) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const std::complex<float> bad : {std::complex<float>(nan, 0), std::complex<float>(0, inf),
                                        std::complex<float>(-inf, 1)}) {
    CsiPacket p = Good();
    p.h[17] = bad;
    EXPECT_EQ(Submit(p), PacketResult::kNonFinite);
  }
  CsiPacket p = Good();
  p.rssi_dbm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Submit(p), PacketResult::kNonFinite);
  p = Good();
  p.center_frequency_hz = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Submit(p), PacketResult::kNonFinite);
}

TEST(BadInput, SamplesWhosePowerOverflowsAreNonFinite) {
  // Finite floats whose products x x^H overflow float: refused before the
  // transmitter gets any state (an inf R_i would poison its window sum).
  Frontend f(testing::OnDemand(), ArrayGeometry::Square19mm());
  CsiPacket p = Good();
  p.h[5] = std::complex<float>(1e30f, 0.0f);
  EXPECT_EQ(f.AddPacket(p).result, PacketResult::kNonFinite);
  EXPECT_EQ(f.num_transmitters(), 0u);
  EXPECT_EQ(f.counters().count(PacketResult::kNonFinite), 1u);
  p = Good();
  p.t_ns += 1000;
  EXPECT_EQ(f.AddPacket(p).result, PacketResult::kAccepted);
  EXPECT_TRUE(f.EstimateNow(p.transmitter));
}

TEST(BadInput, UnknownBandwidthAndChannel) {
  CsiPacket p = Good();
  p.bandwidth = Bandwidth::kUnknown;
  EXPECT_EQ(Submit(p), PacketResult::kUnknownBandwidth);
  p = Good();
  p.channel = 200;
  EXPECT_EQ(Submit(p), PacketResult::kUnknownChannel);
  p = Good();
  p.channel = 0;
  EXPECT_EQ(Submit(p), PacketResult::kUnknownChannel);
  p = Good();
  p.channel = 0;
  p.center_frequency_hz = 50e6;  // not a WiFi carrier
  EXPECT_EQ(Submit(p), PacketResult::kUnknownChannel);
  p = Good();
  p.channel = 0;
  p.center_frequency_hz = 5210e6;  // an explicit carrier needs no channel number
  EXPECT_EQ(Submit(p), PacketResult::kAccepted);
}

TEST(BadInput, UnsortedOrDuplicateTimestampsPerTransmitter) {
  Frontend f(testing::OnDemand(), ArrayGeometry::Square19mm());
  CsiPacket p = Good();
  p.t_ns = 5000;
  EXPECT_EQ(f.AddPacket(p).result, PacketResult::kAccepted);
  EXPECT_EQ(f.AddPacket(p).result, PacketResult::kTimestampNotIncreasing);  // duplicate
  p.t_ns = 4000;
  EXPECT_EQ(f.AddPacket(p).result, PacketResult::kTimestampNotIncreasing);  // older
  CsiPacket other = Good();
  other.transmitter = "another";
  other.t_ns = 4000;  // other transmitters keep their own order
  EXPECT_EQ(f.AddPacket(other).result, PacketResult::kAccepted);
  p.t_ns = 6000;
  EXPECT_EQ(f.AddPacket(p).result, PacketResult::kAccepted);
  EXPECT_EQ(f.counters().count(PacketResult::kTimestampNotIncreasing), 2u);
  EXPECT_EQ(f.counters().accepted, 3u);
}

TEST(BadInput, ExtremeTimestampsDoNotOverflow) {
  FrontendOptions o = testing::OnDemand();
  o.window_s = 0.5;
  o.emit_rate_hz = 10.0;
  o.max_transmitters = 1;
  Frontend f(o, ArrayGeometry::Square19mm());
  CsiPacket p = Good();
  p.t_ns = std::numeric_limits<int64_t>::min() + 1;
  EXPECT_EQ(f.AddPacket(p).result, PacketResult::kAccepted);
  p.t_ns = std::numeric_limits<int64_t>::max() - 1;
  const AddResult r = f.AddPacket(p);
  EXPECT_EQ(r.result, PacketResult::kAccepted);
  ASSERT_TRUE(r.bearing);
  EXPECT_EQ(r.bearing->packet_count, 1);  // the old packet left the window
  p.transmitter = "other";  // the only slot was used 1 ns ago: no room
  p.t_ns = std::numeric_limits<int64_t>::max();
  EXPECT_EQ(f.AddPacket(p).result, PacketResult::kTooManyTransmitters);
}

TEST(BadInput, TooManyTransmitters) {
  FrontendOptions o = testing::OnDemand();
  o.max_transmitters = 2;
  o.transmitter_idle_s = 1.0;
  Frontend f(o, ArrayGeometry::Square19mm());
  CsiPacket p = Good();
  for (const char* id : {"a", "b"}) {
    p.transmitter = id;
    EXPECT_EQ(f.AddPacket(p).result, PacketResult::kAccepted);
  }
  p.transmitter = "c";
  p.t_ns += 500'000'000;  // a and b silent for 0.5 s only
  EXPECT_EQ(f.AddPacket(p).result, PacketResult::kTooManyTransmitters);
  EXPECT_EQ(f.num_transmitters(), 2u);
  p.t_ns += 1'000'000'000;  // now idle beyond 1 s: the idlest makes room
  EXPECT_EQ(f.AddPacket(p).result, PacketResult::kAccepted);
  EXPECT_EQ(f.num_transmitters(), 2u);
  EXPECT_EQ(f.counters().transmitters_dropped, 1u);
  EXPECT_EQ(f.counters().count(PacketResult::kTooManyTransmitters), 1u);
}

// A flood of one-packet transmitter identities (an attacker, or more BSSIDs
// than the table holds) cycles through the slots of transmitters without a
// bearing yet: transmitters that arrive during it still reach their bearing,
// one producing bearings is never pushed out, and the table stays bounded.
TEST(BadInput, AFloodOfTransmittersKeepsNoRealOneOut) {
  FrontendOptions o = testing::OnDemand();
  o.min_window_packets = 3;
  o.max_transmitters = 8;
  o.transmitter_idle_s = 1e6;  // nobody goes idle: only the eviction makes room
  Frontend f(o, ArrayGeometry::Square19mm());
  CsiPacket p = Good();
  int64_t t = 1'000'000;
  int too_many = 0, flood_sent = 0;
  std::map<std::string, int> bearings, refused;
  auto send = [&](const std::string& id) {
    p.transmitter = id;
    p.t_ns = t += 1000;
    const AddResult r = f.AddPacket(p);
    if (r.result == PacketResult::kTooManyTransmitters) ++too_many;
    if (r.result != PacketResult::kAccepted) ++refused[id];
    if (r.bearing) ++bearings[id];
    EXPECT_LE(f.num_transmitters(), 8u);
  };
  for (int i = 0; i < 3; ++i) send("established");
  ASSERT_EQ(bearings["established"], 1);
  constexpr int kFlood = 10000;
  for (int i = 0; flood_sent < kFlood; ++i) {
    send("established");
    if (i < 3) send("early");                    // arrives as the flood starts
    if (i >= 1000 && i < 1003) send("late");     // in the middle of it
    for (int j = 0; j < 3 && flood_sent < kFlood; ++j) send("flood-" + std::to_string(flood_sent++));
  }
  EXPECT_EQ(too_many, 0);
  EXPECT_TRUE(refused.empty());
  EXPECT_EQ(bearings["early"], 1);
  EXPECT_EQ(bearings["late"], 1);
  // Every identity beyond the 8 slots cost one eviction, no real one among
  // them: none was evicted and came back.
  EXPECT_EQ(f.counters().transmitters_evicted, static_cast<uint64_t>(kFlood + 3 - 8));
  EXPECT_EQ(f.counters().transmitters_dropped, 0u);
  // Only transmitters producing bearings left: a new one is refused, as
  // before (they are dropped only when idle).
  FrontendOptions small = testing::OnDemand();  // a bearing at the first packet
  small.max_transmitters = 2;
  Frontend g(small, ArrayGeometry::Square19mm());
  for (const char* id : {"a", "b", "c"}) {
    p.transmitter = id;
    p.t_ns = t += 1000;
    EXPECT_EQ(g.AddPacket(p).result,
              std::string(id) == "c" ? PacketResult::kTooManyTransmitters : PacketResult::kAccepted);
  }
  EXPECT_EQ(g.counters().transmitters_evicted, 0u);
}

TEST(BadInput, ReasonsHaveNames) {
  for (size_t i = 0; i < kNumPacketResults; ++i) {
    EXPECT_STRNE(ToString(static_cast<PacketResult>(i)), "unknown") << i;
  }
  EXPECT_STREQ(ToString(PacketResult::kLowRssi), "low_rssi");
}

TEST(BadInput, CheckPacketFillsTheInfo) {
  PacketInfo info;
  CsiPacket p = Good();
  p.subcarriers.clear();  // the standard 80 MHz data table by size
  ASSERT_EQ(CheckPacket(p, 4, &info), PacketResult::kAccepted);
  EXPECT_EQ(info.num_subcarriers, 234);
  EXPECT_EQ(info.subcarriers->front(), -122);
  EXPECT_DOUBLE_EQ(info.center_frequency_hz, 5210e6);
}

}  // namespace
}  // namespace viwid::csi
