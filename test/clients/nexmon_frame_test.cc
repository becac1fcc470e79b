// nexmon_csi frames built byte by byte from the documented layout: each chip
// format and bandwidth decoded to the values put in, every malformed case
// named; the per-core assembly (complete, missing cores, duplicates, other
// cores, interleaved APs, bounded); the link layers a capture holds them in.
#include <gtest/gtest.h>

#include "nexmon_test_frames.h"
#include "viwid/tool/nexmon_assembler.h"
#include "viwid/tool/nexmon_frame.h"
#include "viwid/tool/udp_payload.h"

namespace viwid::tool {
namespace {

using testing::ByteVec;
using testing::Chanspec;
using testing::FrameBytes;
using testing::FrameHeader;
using testing::PackInt16;

int FftSize(int mhz) { return mhz * 16 / 5; }

NexmonFrameError Decode(const ByteVec& b, NexmonFrame* f, NexmonChip chip = NexmonChip::kAuto) {
  return DecodeNexmonFrame(b.data(), b.size(), chip, f);
}

// Header fields come out where the layout puts them, for all bandwidths.
TEST(NexmonFrame, Int16FormatAtEveryBandwidth) {
  for (int mhz : {20, 40, 80}) {
    for (uint16_t chip : {uint16_t{1}, uint16_t{101}}) {  // bcm4339, bcm43455c0
      FrameHeader h;
      h.rssi = -61;
      h.frame_control = 0x08;
      h.sequence_control = 0xabc1;
      h.core = 2;
      h.stream = 1;
      h.chanspec = Chanspec(mhz == 20 ? 6 : 155, mhz);
      h.chip = chip;
      std::vector<uint32_t> words;
      for (int i = 0; i < FftSize(mhz); ++i) words.push_back(PackInt16(i - 100, -3 * i));
      NexmonFrame f;
      ASSERT_EQ(Decode(FrameBytes(h, words), &f), NexmonFrameError::kOk) << mhz;
      EXPECT_EQ(f.rssi_dbm, -61);
      EXPECT_EQ(f.frame_control, 0x08);
      EXPECT_EQ(f.MacString(), "02:11:22:33:44:01");
      EXPECT_EQ(f.sequence_control, 0xabc1);
      EXPECT_EQ(f.core, 2);
      EXPECT_EQ(f.spatial_stream, 1);
      EXPECT_EQ(f.channel, mhz == 20 ? 6 : 155);
      EXPECT_EQ(f.bandwidth_mhz, mhz);
      EXPECT_EQ(f.chip, chip == 1 ? NexmonChip::kBcm4339 : NexmonChip::kBcm43455c0);
      ASSERT_EQ(f.bins.size(), static_cast<size_t>(FftSize(mhz)));
      for (int i = 0; i < FftSize(mhz); ++i) {
        EXPECT_EQ(f.bins[static_cast<size_t>(i)], std::complex<float>(i - 100.0f, -3.0f * i));
      }
      // FFT order: bin 0 is k = 0, the last bin is k = -1, bin N/2 is k = -N/2.
      EXPECT_EQ(f.BinOf(0), 0u);
      EXPECT_EQ(f.BinOf(-1), static_cast<size_t>(FftSize(mhz) - 1));
      EXPECT_EQ(f.BinOf(-FftSize(mhz) / 2), static_cast<size_t>(FftSize(mhz) / 2));
    }
  }
}

// Words composed bit by bit (not by the test's packer) decode to the
// values worked out by hand.
TEST(NexmonFrame, PackedFloatWordsByHand) {
  // bcm4366c0 (M = 12, E = 6): sign_re bit 29, mantissa_re bits 18..28,
  // sign_im bit 17, mantissa_im bits 6..16, exponent bits 0..5.
  const uint32_t w4366 = (1u << 29) | (3u << 18) | (5u << 6) | 62u;  // -3 * 2^-2, 5 * 2^-2
  const uint32_t w4366b = (1000u << 18) | (1u << 17) | (7u << 6) | 4u;  // 1000 * 16, -7 * 16
  // bcm4358 (M = 9, E = 5): sign_re bit 22, mantissa_re bits 14..21, sign_im
  // bit 13, mantissa_im bits 5..12, exponent bits 0..4.
  const uint32_t w4358 = (7u << 14) | (1u << 13) | (2u << 5) | 1u;          // 14, -4
  const uint32_t w4358b = (1u << 22) | (255u << 14) | (255u << 5) | 0x10u;  // exponent -16
  for (int mhz : {20, 40, 80}) {
    FrameHeader h;
    h.chanspec = Chanspec(mhz == 80 ? 42 : mhz == 40 ? 38 : 36, mhz);
    std::vector<uint32_t> words(static_cast<size_t>(FftSize(mhz)), 0);
    words[0] = w4366;
    words[1] = w4366b;
    h.chip = 106;
    NexmonFrame f;
    ASSERT_EQ(Decode(FrameBytes(h, words), &f), NexmonFrameError::kOk);
    EXPECT_EQ(f.chip, NexmonChip::kBcm4366c0);
    EXPECT_EQ(f.bins[0], std::complex<float>(-0.75f, 1.25f));
    EXPECT_EQ(f.bins[1], std::complex<float>(16000.0f, -112.0f));
    EXPECT_EQ(f.bins[2], std::complex<float>(0.0f, 0.0f));
    words[0] = w4358;
    words[1] = w4358b;
    h.chip = 3;
    ASSERT_EQ(Decode(FrameBytes(h, words), &f), NexmonFrameError::kOk);
    EXPECT_EQ(f.chip, NexmonChip::kBcm4358);
    EXPECT_EQ(f.bins[0], std::complex<float>(14.0f, -4.0f));
    EXPECT_EQ(f.bins[1], std::complex<float>(-255.0f / 65536.0f, 255.0f / 65536.0f));
  }
}

TEST(NexmonFrame, TheTestPackerRoundTripsWithinTheMantissa) {
  for (auto [m, e, chip] : {std::tuple{12, 6, uint16_t{106}}, std::tuple{9, 5, uint16_t{3}}}) {
    FrameHeader h;
    h.chip = chip;
    h.chanspec = Chanspec(36, 20);
    std::vector<std::complex<double>> v;
    std::vector<uint32_t> words;
    std::mt19937 rng(3);
    std::normal_distribution<double> g(0.0, 300.0);
    for (int i = 0; i < 64; ++i) {
      v.emplace_back(g(rng), g(rng));
      words.push_back(testing::PackFloat(v.back().real(), v.back().imag(), m, e));
    }
    NexmonFrame f;
    ASSERT_EQ(Decode(FrameBytes(h, words), &f), NexmonFrameError::kOk);
    for (size_t i = 0; i < v.size(); ++i) {
      const double tol = std::max(std::abs(v[i].real()), std::abs(v[i].imag())) /
                         ((1 << (m - 1)) - 1);
      EXPECT_NEAR(f.bins[i].real(), v[i].real(), tol);
      EXPECT_NEAR(f.bins[i].imag(), v[i].imag(), tol);
    }
  }
}

TEST(NexmonFrame, MalformedFramesAreNamed) {
  FrameHeader h;
  h.chanspec = Chanspec(42, 80);
  const std::vector<uint32_t> words(256, PackInt16(1, 1));
  const ByteVec good = FrameBytes(h, words);
  NexmonFrame f;
  ASSERT_EQ(Decode(good, &f), NexmonFrameError::kOk);
  for (size_t n : {size_t{0}, size_t{1}, size_t{17}}) {
    EXPECT_EQ(Decode(ByteVec(good.begin(), good.begin() + static_cast<long>(n)), &f),
              NexmonFrameError::kTooShort)
        << n;
  }
  // Truncated inside the CSI, one word short, one word too many.
  EXPECT_EQ(Decode(ByteVec(good.begin(), good.begin() + 18), &f), NexmonFrameError::kWrongLength);
  EXPECT_EQ(Decode(ByteVec(good.begin(), good.end() - 4), &f), NexmonFrameError::kWrongLength);
  EXPECT_EQ(Decode(ByteVec(good.begin(), good.end() - 1), &f), NexmonFrameError::kWrongLength);
  ByteVec longer = good;
  testing::PutLe32(&longer, 0);
  EXPECT_EQ(Decode(longer, &f), NexmonFrameError::kWrongLength);
  // 80 MHz words under a 20 MHz chanspec.
  FrameHeader narrow = h;
  narrow.chanspec = Chanspec(36, 20);
  EXPECT_EQ(Decode(FrameBytes(narrow, words), &f), NexmonFrameError::kWrongLength);

  FrameHeader bad = h;
  bad.magic = 0x1112;
  EXPECT_EQ(Decode(FrameBytes(bad, words), &f), NexmonFrameError::kBadMagic);
  bad.magic = 0x2211;
  EXPECT_EQ(Decode(FrameBytes(bad, words), &f), NexmonFrameError::kBadMagic);

  bad = h;
  bad.chip = 7;
  EXPECT_EQ(Decode(FrameBytes(bad, words), &f), NexmonFrameError::kUnknownChip);
  // ... unless the format is given.
  EXPECT_EQ(Decode(FrameBytes(bad, words), &f, NexmonChip::kBcm43455c0), NexmonFrameError::kOk);
  EXPECT_EQ(f.bins[5], std::complex<float>(1.0f, 1.0f));

  bad = h;
  bad.chanspec = static_cast<uint16_t>(42 | (5 << 11) | (3 << 14));  // 160 MHz
  EXPECT_EQ(Decode(FrameBytes(bad, words), &f), NexmonFrameError::kBadBandwidth);
  bad.chanspec = static_cast<uint16_t>(42 | (1 << 11) | (3 << 14));  // 10 MHz
  EXPECT_EQ(Decode(FrameBytes(bad, words), &f), NexmonFrameError::kBadBandwidth);
  bad.chanspec = static_cast<uint16_t>(6 | (4 << 11) | (3 << 14));  // 5 GHz band, channel 6
  EXPECT_EQ(Decode(FrameBytes(bad, words), &f), NexmonFrameError::kBadChanspec);
  bad.chanspec = static_cast<uint16_t>(42 | (4 << 11));  // 2.4 GHz band, channel 42
  EXPECT_EQ(Decode(FrameBytes(bad, words), &f), NexmonFrameError::kBadChanspec);
  bad.chanspec = static_cast<uint16_t>(0 | (4 << 11) | (3 << 14));  // channel 0
  EXPECT_EQ(Decode(FrameBytes(bad, words), &f), NexmonFrameError::kBadChanspec);
}

TEST(NexmonFrame, UsableTonesLeaveOutGuardsDcAndThePhyStatusBins) {
  EXPECT_EQ(NexmonUsableTones(20).size(), 52u);
  EXPECT_EQ(NexmonUsableTones(40).size(), 113u);
  EXPECT_EQ(NexmonUsableTones(80).size(), 241u);
  EXPECT_TRUE(NexmonUsableTones(160).empty());
  for (int mhz : {20, 40, 80}) {
    const std::vector<int>& k = NexmonUsableTones(mhz);
    EXPECT_TRUE(std::is_sorted(k.begin(), k.end()));
    const std::vector<int> left_out =
        mhz == 20 ? std::vector<int>{0, 27, 28, 29, 30} : std::vector<int>{-1, 0, 1, 2};
    for (int bad : left_out) EXPECT_EQ(std::count(k.begin(), k.end(), bad), 0) << mhz << " " << bad;
  }
}

// ---- Assembly -----------------------------------------------------------------

// Frame of `core` whose bin i holds (100 * core + i, seq).
ByteVec CoreFrame(int core, uint16_t seq, int mhz = 80, uint8_t mac_last = 1, int stream = 0) {
  FrameHeader h;
  h.core = core;
  h.stream = stream;
  h.sequence_control = seq;
  h.mac[5] = mac_last;
  h.chip = 101;
  h.chanspec = Chanspec(mhz == 20 ? 36 : 42, mhz);
  std::vector<uint32_t> words;
  for (int i = 0; i < FftSize(mhz); ++i) {
    words.push_back(PackInt16(100 * core + 10 * stream + (i % 64), seq & 0x7fff));
  }
  return FrameBytes(h, words);
}

void Add(NexmonAssembler* a, const ByteVec& b, int64_t t, std::vector<v1::CsiPacket>* out) {
  a->AddPayload(b.data(), b.size(), t, NexmonChip::kAuto, out);
}

TEST(NexmonAssembly, FourCoresMakeOneFourAntennaPacket) {
  for (int mhz : {20, 40, 80}) {
    NexmonAssembler a(NexmonAssemblyOptions{});
    std::vector<v1::CsiPacket> out;
    for (int core : {2, 0, 3, 1}) Add(&a, CoreFrame(core, 0x50, mhz), 1000 + core, &out);
    ASSERT_EQ(out.size(), 1u) << a.counts().Summary();
    const v1::CsiPacket& p = out[0];
    EXPECT_EQ(p.timestamp_ns(), 1002);  // the first frame's
    EXPECT_EQ(p.transmitter_mac(), "02:11:22:33:44:01");
    EXPECT_EQ(p.num_rx(), 4u);
    EXPECT_EQ(p.num_tx(), 1u);
    EXPECT_EQ(p.channel(), mhz == 20 ? 36u : 42u);
    EXPECT_EQ(p.sequence(), 5u);  // 0x50 >> 4
    EXPECT_EQ(p.rssi_dbm(), -45);
    EXPECT_EQ(p.subcarrier_table(), v1::SUBCARRIER_TABLE_CUSTOM);
    const std::vector<int>& tones = NexmonUsableTones(mhz);
    ASSERT_EQ(static_cast<size_t>(p.subcarrier_indices_size()), tones.size());
    ASSERT_EQ(static_cast<size_t>(p.csi_size()), 2 * 4 * tones.size());
    const int n = FftSize(mhz);
    for (size_t i = 0; i < tones.size(); ++i) {
      EXPECT_EQ(p.subcarrier_indices(static_cast<int>(i)), tones[i]);
      const int bin = tones[i] < 0 ? tones[i] + n : tones[i];
      for (int m = 0; m < 4; ++m) {  // antenna m = core m
        EXPECT_EQ(p.csi(static_cast<int>(2 * (i * 4 + static_cast<size_t>(m)))),
                  100.0f * m + static_cast<float>(bin % 64));
      }
    }
    EXPECT_EQ(a.counts().packets, 1u);
    EXPECT_EQ(a.open_groups(), 0u);
  }
}

TEST(NexmonAssembly, AntennasAreTheCoresOfTheMaskInOrder) {
  NexmonAssemblyOptions o;
  o.core_mask = 0x0a;  // cores 1 and 3
  o.stream_mask = 0x03;
  NexmonAssembler a(o);
  std::vector<v1::CsiPacket> out;
  for (int core : {3, 1}) {
    for (int s : {1, 0}) Add(&a, CoreFrame(core, 0x70, 20, 1, s), 5, &out);
  }
  ASSERT_EQ(out.size(), 1u) << a.counts().Summary();
  EXPECT_EQ(out[0].num_rx(), 2u);
  EXPECT_EQ(out[0].num_tx(), 2u);
  // Tone 0 (k = -26, bin 38): order rx (core 1, core 3), then tx (stream 0, 1).
  const float expect[] = {100 + 38, 110 + 38, 300 + 38, 310 + 38};
  for (int j = 0; j < 4; ++j) EXPECT_EQ(out[0].csi(2 * j), expect[j]) << j;
  // A core outside the mask is counted, not used.
  Add(&a, CoreFrame(0, 0x80, 20), 6, &out);
  EXPECT_EQ(a.counts().unexpected_core, 1u);
  Add(&a, CoreFrame(1, 0x80, 20, 1, 4), 6, &out);
  EXPECT_EQ(a.counts().unexpected_stream, 1u);
  EXPECT_NE(a.counts().Summary().find("seen: cores 0x0b, streams 0x13"), std::string::npos)
      << a.counts().Summary();
}

TEST(NexmonAssembly, MissingCoresAreCountedAndNeverEmitted) {
  NexmonAssemblyOptions o;
  o.max_group_span_ns = 50;
  NexmonAssembler a(o);
  std::vector<v1::CsiPacket> out;
  for (int core : {0, 1, 3}) Add(&a, CoreFrame(core, 0x10), 0, &out);  // core 2 lost
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(a.open_groups(), 1u);
  // The next packet, after the span: the old group is given up.
  for (int core : {0, 1, 2, 3}) Add(&a, CoreFrame(core, 0x20), 100, &out);
  EXPECT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].sequence(), 2u);
  EXPECT_EQ(a.counts().incomplete_packets, 1u);
  // Expire without new frames (the live bridge when the air goes quiet).
  Add(&a, CoreFrame(0, 0x30), 200, &out);
  a.Expire(251);
  EXPECT_EQ(a.counts().incomplete_packets, 2u);
  EXPECT_EQ(a.open_groups(), 0u);
  // Flush at the end of a capture.
  Add(&a, CoreFrame(0, 0x40), 300, &out);
  a.Flush();
  EXPECT_EQ(a.counts().incomplete_packets, 3u);
  EXPECT_EQ(out.size(), 1u);
}

TEST(NexmonAssembly, TruncatedAndBadFramesInsideAGroup) {
  NexmonAssembler a(NexmonAssemblyOptions{});
  std::vector<v1::CsiPacket> out;
  ByteVec cut = CoreFrame(2, 0x10);
  cut.resize(cut.size() - 100);
  ByteVec wrong_magic = CoreFrame(3, 0x10);
  wrong_magic[0] = 0x12;
  Add(&a, CoreFrame(0, 0x10), 0, &out);
  Add(&a, CoreFrame(1, 0x10), 0, &out);
  Add(&a, cut, 0, &out);
  Add(&a, wrong_magic, 0, &out);
  Add(&a, ByteVec{0x11}, 0, &out);
  a.Flush();
  EXPECT_TRUE(out.empty());
  const NexmonCounts& c = a.counts();
  EXPECT_EQ(c.frames, 5u);
  EXPECT_EQ(c.malformed[static_cast<size_t>(NexmonFrameError::kWrongLength)], 1u);
  EXPECT_EQ(c.malformed[static_cast<size_t>(NexmonFrameError::kBadMagic)], 1u);
  EXPECT_EQ(c.malformed[static_cast<size_t>(NexmonFrameError::kTooShort)], 1u);
  EXPECT_EQ(c.malformed_total(), 3u);
  EXPECT_EQ(c.incomplete_packets, 1u);
  EXPECT_EQ(c.Summary(),
            "frames 5, packets 0, malformed 3 (too_short 1, bad_magic 1, wrong_length 1), "
            "incomplete packets 1");
}

TEST(NexmonAssembly, DuplicatesAndInconsistentGroups) {
  NexmonAssembler a(NexmonAssemblyOptions{});
  std::vector<v1::CsiPacket> out;
  Add(&a, CoreFrame(0, 0x10), 0, &out);
  Add(&a, CoreFrame(0, 0x10), 0, &out);
  EXPECT_EQ(a.counts().duplicate_frames, 1u);
  for (int core : {1, 2, 3}) Add(&a, CoreFrame(core, 0x10), 0, &out);
  EXPECT_EQ(out.size(), 1u);
  // Same MAC and sequence, another bandwidth: the group is dropped.
  Add(&a, CoreFrame(0, 0x20, 80), 0, &out);
  Add(&a, CoreFrame(1, 0x20, 20), 0, &out);
  EXPECT_EQ(a.counts().inconsistent_packets, 1u);
  EXPECT_EQ(a.open_groups(), 0u);
}

TEST(NexmonAssembly, InterleavedApsAndABoundedBuffer) {
  NexmonAssemblyOptions o;
  o.max_open_groups = 4;
  NexmonAssembler a(o);
  std::vector<v1::CsiPacket> out;
  // Two APs whose frames interleave, same sequence numbers.
  for (int core = 0; core < 4; ++core) {
    Add(&a, CoreFrame(core, 0x10, 20, 1), 0, &out);
    Add(&a, CoreFrame(core, 0x10, 20, 2), 0, &out);
  }
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].transmitter_mac(), "02:11:22:33:44:01");
  EXPECT_EQ(out[1].transmitter_mac(), "02:11:22:33:44:02");
  // A flood of single frames never holds more than four groups.
  for (uint16_t seq = 0; seq < 100; ++seq) Add(&a, CoreFrame(0, seq << 4, 20), 0, &out);
  EXPECT_EQ(a.open_groups(), 4u);
  EXPECT_EQ(a.counts().incomplete_packets, 96u);
  // The bound keeps the newest: their missing cores still complete them.
  for (int core = 1; core < 4; ++core) Add(&a, CoreFrame(core, 99 << 4, 20), 0, &out);
  EXPECT_EQ(out.size(), 3u);
}

TEST(NexmonAssembly, ApIdOverrideAndRejectedPackets) {
  NexmonAssemblyOptions o;
  o.core_mask = 0x1;
  o.ap_id = "office-ap";
  NexmonAssembler a(o);
  std::vector<v1::CsiPacket> out;
  Add(&a, CoreFrame(0, 0x10), 0, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].transmitter_mac(), "office-ap");
  EXPECT_EQ(out[0].num_rx(), 1u);
  // All-zero CSI: assembled, then refused by the input checks and counted.
  FrameHeader h;
  h.chanspec = Chanspec(42, 80);
  const ByteVec zero = FrameBytes(h, std::vector<uint32_t>(256, 0));
  Add(&a, zero, 0, &out);
  EXPECT_EQ(out.size(), 1u);
  EXPECT_EQ(a.counts().rejected_packets, 1u);
  EXPECT_EQ(a.counts().first_rejection, "all_zero_csi in csi");
}

TEST(NexmonAssembly, MasksParseLikeMakecsiparams) {
  uint8_t m = 0;
  EXPECT_TRUE(ParseNexmonMask("0xf", &m));
  EXPECT_EQ(m, 0x0f);
  EXPECT_TRUE(ParseNexmonMask("3", &m));
  EXPECT_EQ(m, 3);
  for (const char* bad : {"", "0", "0x100", "-1", "f", "1x", "0x"}) {
    EXPECT_FALSE(ParseNexmonMask(bad, &m)) << bad;
  }
}

// ---- Link layers ----------------------------------------------------------------

TEST(UdpPayload, EveryLinkTypeOfACapture) {
  const ByteVec payload = CoreFrame(0, 0x10, 20);
  const ByteVec ip = testing::Ipv4Udp(payload);
  ByteVec vlan(12, 0x02);
  testing::PutBe16(&vlan, 0x8100);
  testing::PutBe16(&vlan, 7);
  testing::PutBe16(&vlan, 0x0800);
  vlan.insert(vlan.end(), ip.begin(), ip.end());
  ByteVec sll2;
  testing::PutBe16(&sll2, 0x0800);
  sll2.resize(20, 0);
  sll2.insert(sll2.end(), ip.begin(), ip.end());
  ByteVec padded = testing::Ethernet(ip);
  padded.resize(padded.size() + 4, 0xee);  // an FCS the capture kept
  const std::vector<std::pair<int, ByteVec>> cases = {
      {1, testing::Ethernet(ip)}, {1, vlan},  {1, padded},   {113, testing::LinuxCooked(ip)},
      {276, sll2},                {12, ip},   {101, ip},     {228, ip}};
  for (const auto& [link, bytes] : cases) {
    const uint8_t* p = nullptr;
    size_t n = 0;
    ASSERT_EQ(FindUdpPayload(link, bytes.data(), bytes.size(), 5500, &p, &n),
              UdpPayloadResult::kPayload)
        << link;
    EXPECT_EQ(ByteVec(p, p + n), payload) << link;
  }
  EXPECT_TRUE(IsSupportedLinkType(113));
  EXPECT_FALSE(IsSupportedLinkType(127));  // 802.11 radiotap: not what nexmon_csi sends
}

TEST(UdpPayload, OtherTrafficTruncationAndFragments) {
  const ByteVec ip = testing::Ipv4Udp(CoreFrame(0, 0x10, 20));
  const uint8_t* p = nullptr;
  size_t n = 0;
  auto find = [&](const ByteVec& b, uint16_t port = 5500) {
    return FindUdpPayload(1, b.data(), b.size(), port, &p, &n);
  };
  EXPECT_EQ(find(testing::Ethernet(ip), 5501), UdpPayloadResult::kOtherTraffic);
  EXPECT_EQ(find(testing::Ethernet(ip, 0x86dd)), UdpPayloadResult::kOtherTraffic);  // IPv6
  EXPECT_EQ(find(testing::Ethernet(ip, 0x0806)), UdpPayloadResult::kOtherTraffic);  // ARP
  ByteVec tcp = ip;
  tcp[9] = 6;
  EXPECT_EQ(find(testing::Ethernet(tcp)), UdpPayloadResult::kOtherTraffic);
  const ByteVec full = testing::Ethernet(ip);
  for (size_t cut : {size_t{5}, size_t{20}, size_t{40}, full.size() - 1}) {
    EXPECT_EQ(find(ByteVec(full.begin(), full.begin() + static_cast<long>(cut))),
              UdpPayloadResult::kTruncated)
        << cut;
  }
  ByteVec fragment = ip;
  fragment[6] = 0x20;  // more fragments
  EXPECT_EQ(find(testing::Ethernet(fragment)), UdpPayloadResult::kFragment);
  ByteVec bad_ihl = ip;
  bad_ihl[0] = 0x44;
  EXPECT_EQ(find(testing::Ethernet(bad_ihl)), UdpPayloadResult::kMalformed);
  ByteVec bad_udp_len = ip;
  bad_udp_len[24] = 0xff;
  EXPECT_EQ(find(testing::Ethernet(bad_udp_len)), UdpPayloadResult::kMalformed);
}

}  // namespace
}  // namespace viwid::tool
