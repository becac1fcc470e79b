// `viwid import --nexmon-pcap`: captures written by the test through libpcap,
// holding nexmon_csi frames whose CSI was synthesized for a known geometry
// (NexmonScene), read back and run through the CSI frontend: the bearings
// agree with the geometry (the bar: within 3 degrees at the median)
// for every chip format and bandwidth. Captures with other traffic, damaged
// frames, lost cores and a short snap length are counted, never fatal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>

#include "nexmon_test_frames.h"
#include "tool_runner.h"
#include "viwid/csi/frontend.h"
#include "viwid/daemon/translate.h"
#include "viwid/io/recording.h"
#include "viwid/tool/errors.h"
#include "viwid/tool/nexmon_pcap.h"

namespace viwid::tool {
namespace {

using testing::ByteVec;
using testing::NexmonScene;
using testing::PcapRecord;

constexpr int64_t kEpochNs = 1'700'000'000'000'000'000;  // a Unix-time capture

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/viwid_nexmon_" + std::to_string(::getpid()) + "_" + name;
}

struct Capture {
  std::vector<PcapRecord> records;
  std::map<std::string, size_t> ap_of_mac;
};

// `seconds` of packets from every AP of the scene at `rate_hz` each, the
// frames of one packet (one per core) 20 us apart, wrapped by `wrap`.
template <typename Wrap>
Capture SceneCapture(NexmonScene* scene, NexmonChip chip, int mhz, double seconds, double rate_hz,
                     Wrap wrap) {
  Capture c;
  const int n = static_cast<int>(seconds * rate_hz);
  for (int i = 0; i < n; ++i) {
    for (size_t ap = 0; ap < scene->num_aps(); ++ap) {
      const double s = (i + ap / static_cast<double>(scene->num_aps())) / rate_hz;
      testing::FrameHeader h;
      h.mac = scene->Mac(ap);
      h.sequence_control = static_cast<uint16_t>((i & 0xfff) << 4);
      int64_t t = kEpochNs + static_cast<int64_t>(s * 1e9);
      for (const ByteVec& f : testing::PacketFrames(scene->Packet(ap, s), chip, h, mhz)) {
        c.records.push_back({t, wrap(f)});
        t += 20'000;
      }
      c.ap_of_mac[scene->MacString(ap)] = ap;
    }
  }
  return c;
}

ByteVec InEthernet(const ByteVec& f) { return testing::Ethernet(testing::Ipv4Udp(f)); }

struct BearingErrors {
  std::vector<double> deg;
  double Median() const { return Quantile(0.5); }
  double Quantile(double q) const {
    if (deg.empty()) return 1e9;
    std::vector<double> d = deg;
    std::sort(d.begin(), d.end());
    return d[static_cast<size_t>(q * static_cast<double>(d.size() - 1))];
  }
};

// The packets through the frontend with its default options, each bearing
// against the true direction of its AP at the bearing's time.
BearingErrors FrontendErrors(const std::vector<v1::CsiPacket>& packets, const NexmonScene& scene,
                             const std::map<std::string, size_t>& ap_of_mac) {
  csi::Frontend frontend(csi::FrontendOptions{}, scene.array());
  BearingErrors e;
  for (const v1::CsiPacket& msg : packets) {
    csi::CsiPacket p;
    std::string error;
    EXPECT_TRUE(daemon::ToCsiPacket(msg, &p, &error)) << error;
    const csi::AddResult r = frontend.AddPacket(p);
    EXPECT_EQ(r.result, csi::PacketResult::kAccepted) << csi::ToString(r.result);
    if (!r.bearing) continue;
    const size_t ap = ap_of_mac.at(r.bearing->transmitter);
    const double truth = scene.TrueAzimuth(ap, static_cast<double>(r.bearing->t_ns - kEpochNs) / 1e9);
    e.deg.push_back(std::abs(csi::WrapAngle(r.bearing->azimuth_rad - truth)) * 180.0 / csi::kPi);
  }
  return e;
}

struct Format {
  NexmonChip chip;
  int mhz;
};

class NexmonPcapGeometry : public ::testing::TestWithParam<Format> {};

TEST_P(NexmonPcapGeometry, BearingsOfTheImportedCaptureMatchTheGeometry) {
  const Format f = GetParam();
  NexmonScene scene(f.mhz, 7);
  const Capture c = SceneCapture(&scene, f.chip, f.mhz, 4.0, 50.0, InEthernet);
  const std::string path = TempPath(std::string(ToString(f.chip)) + "_" + std::to_string(f.mhz) +
                                    ".pcap");
  ASSERT_TRUE(testing::WritePcap(path, 1, c.records));
  NexmonPcapOptions o;  // defaults: cores 0xf, stream 0x1, chip from the frames
  NexmonPcapReport rep;
  const std::vector<v1::CsiPacket> packets = ReadNexmonPcap(path, o, &rep);
  std::remove(path.c_str());
  EXPECT_EQ(rep.records, c.records.size());
  EXPECT_EQ(rep.counts.frames, c.records.size());
  ASSERT_EQ(packets.size(), c.records.size() / 4) << rep.Problems();
  EXPECT_EQ(rep.Problems(), "");
  EXPECT_EQ(packets.front().timestamp_ns(), kEpochNs);
  EXPECT_EQ(packets.front().num_rx(), 4u);
  EXPECT_EQ(static_cast<size_t>(packets.front().subcarrier_indices_size()),
            NexmonUsableTones(f.mhz).size());

  const BearingErrors e = FrontendErrors(packets, scene, c.ap_of_mac);
  std::printf("[ nexmon %s %d MHz ] %zu bearings, error median %.2f deg, p90 %.2f deg\n",
              ToString(f.chip), f.mhz, e.deg.size(), e.Median(), e.Quantile(0.9));
  RecordProperty("median_error_deg", std::to_string(e.Median()));
  EXPECT_GE(e.deg.size(), 100u);
  EXPECT_LE(e.Median(), 3.0);
  EXPECT_LE(e.Quantile(0.9), 10.0);
}

INSTANTIATE_TEST_SUITE_P(
    ChipsAndBandwidths, NexmonPcapGeometry,
    ::testing::Values(Format{NexmonChip::kBcm4366c0, 80}, Format{NexmonChip::kBcm4366c0, 40},
                      Format{NexmonChip::kBcm4366c0, 20}, Format{NexmonChip::kBcm43455c0, 80},
                      Format{NexmonChip::kBcm43455c0, 40}, Format{NexmonChip::kBcm43455c0, 20},
                      Format{NexmonChip::kBcm4358, 80}, Format{NexmonChip::kBcm4339, 20}),
    [](const ::testing::TestParamInfo<Format>& i) {
      return std::string("bcm") + ToString(i.param.chip) + "_" + std::to_string(i.param.mhz) +
             "MHz";
    });

// The control: the same capture decoded in the wrong format (int16 instead
// of packed float) does not match the geometry, so the bar above can fail.
TEST(NexmonPcap, TheWrongFormatDoesNotMatchTheGeometry) {
  NexmonScene scene(80, 7);
  const Capture c = SceneCapture(&scene, NexmonChip::kBcm4366c0, 80, 2.0, 50.0, InEthernet);
  const std::string path = TempPath("wrong_format.pcap");
  ASSERT_TRUE(testing::WritePcap(path, 1, c.records));
  NexmonPcapOptions o;
  o.chip = NexmonChip::kBcm43455c0;  // int16 instead of packed float
  const std::vector<v1::CsiPacket> packets = ReadNexmonPcap(path, o);
  std::remove(path.c_str());
  ASSERT_FALSE(packets.empty());
  EXPECT_GT(FrontendErrors(packets, scene, c.ap_of_mac).Median(), 10.0);
}

TEST(NexmonPcap, LinuxCookedAndRawIpCaptures) {
  NexmonScene scene(20, 3);
  for (const auto& [link, wrap] :
       std::vector<std::pair<int, ByteVec (*)(const ByteVec&)>>{
           {113, [](const ByteVec& f) { return testing::LinuxCooked(testing::Ipv4Udp(f)); }},
           {12, [](const ByteVec& f) { return testing::Ipv4Udp(f); }}}) {
    const Capture c = SceneCapture(&scene, NexmonChip::kBcm4366c0, 20, 0.2, 50.0, wrap);
    const std::string path = TempPath("link" + std::to_string(link) + ".pcap");
    ASSERT_TRUE(testing::WritePcap(path, link, c.records));
    NexmonPcapReport rep;
    EXPECT_EQ(ReadNexmonPcap(path, NexmonPcapOptions{}, &rep).size(), c.records.size() / 4) << link;
    EXPECT_EQ(rep.link_type, link);
    std::remove(path.c_str());
  }
}

// What a real capture holds besides the frames, each kind counted.
TEST(NexmonPcap, OtherTrafficDamageAndLostCoresAreCounted) {
  NexmonScene scene(80, 5);
  Capture c = SceneCapture(&scene, NexmonChip::kBcm4366c0, 80, 0.1, 50.0, InEthernet);
  ASSERT_EQ(c.records.size(), 5u * 3 * 4);  // 5 packets of 3 APs, 4 cores
  std::vector<PcapRecord> r = c.records;
  const int64_t t = r.back().t_ns + 1000;
  ByteVec arp(42, 0);
  arp[12] = 0x08;
  arp[13] = 0x06;
  r.push_back({t, arp});                                                        // ARP
  r.push_back({t, testing::Ethernet(testing::Ipv4Udp(ByteVec(30, 1), 53))});      // DNS
  r.erase(r.begin() + 2);                            // packet 0 of AP 0 loses core 2
  ByteVec bad = c.records[5].bytes;
  bad[42] = 0x12;                                    // a wrong magic
  r.push_back({t, bad});
  ByteVec cut = testing::Ethernet(testing::Ipv4Udp(ByteVec(c.records[6].bytes.begin() + 42,
                                                       c.records[6].bytes.end() - 8)));
  r.push_back({t, cut});                             // a frame 8 bytes short
  r.push_back({t, c.records[7].bytes});              // a duplicate frame (a complete group)
  const std::string path = TempPath("mixed.pcap");
  ASSERT_TRUE(testing::WritePcap(path, 1, r));
  NexmonPcapReport rep;
  const std::vector<v1::CsiPacket> packets = ReadNexmonPcap(path, NexmonPcapOptions{}, &rep);
  std::remove(path.c_str());
  EXPECT_EQ(packets.size(), 14u);
  EXPECT_EQ(rep.records, r.size());
  EXPECT_EQ(rep.other_traffic, 2u);
  EXPECT_EQ(rep.counts.malformed[static_cast<size_t>(NexmonFrameError::kBadMagic)], 1u);
  EXPECT_EQ(rep.counts.malformed[static_cast<size_t>(NexmonFrameError::kWrongLength)], 1u);
  // The lost core's packet, and the duplicate's lone group at the end.
  EXPECT_EQ(rep.counts.incomplete_packets, 2u);
  EXPECT_EQ(rep.counts.packets, 14u);
  EXPECT_NE(rep.Problems().find("malformed 2 (bad_magic 1, wrong_length 1)"), std::string::npos)
      << rep.Problems();

  // A snap length shorter than the frames: every record counted as cut short.
  const std::string short_path = TempPath("snaplen.pcap");
  ASSERT_TRUE(testing::WritePcap(short_path, 1, c.records, 200));
  NexmonPcapReport srep;
  EXPECT_TRUE(ReadNexmonPcap(short_path, NexmonPcapOptions{}, &srep).empty());
  std::remove(short_path.c_str());
  EXPECT_EQ(srep.truncated, c.records.size());
  EXPECT_NE(srep.Problems().find("60 record(s) cut short by the capture's snap length"),
            std::string::npos)
      << srep.Problems();
}

TEST(NexmonPcap, FilesThatAreNoCaptureAreRefusedByName) {
  const std::string junk = TempPath("junk.pcap");
  std::ofstream(junk) << "not a capture at all\n";
  try {
    ReadNexmonPcap(junk, NexmonPcapOptions{});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(junk), std::string::npos) << e.what();
  }
  std::remove(junk.c_str());
  EXPECT_THROW(ReadNexmonPcap(TempPath("missing.pcap"), NexmonPcapOptions{}), InputError);
  const std::string radiotap = TempPath("radiotap.pcap");
  ASSERT_TRUE(testing::WritePcap(radiotap, 127, {}));
  try {
    ReadNexmonPcap(radiotap, NexmonPcapOptions{});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("link type 127"), std::string::npos) << e.what();
  }
  std::remove(radiotap.c_str());
}

// The command line: odometry plus a capture into one recording.
TEST(NexmonPcap, ViwidImportWritesTheCaptureIntoARecording) {
  NexmonScene scene(80, 9);
  const Capture c = SceneCapture(&scene, NexmonChip::kBcm4366c0, 80, 0.5, 20.0, InEthernet);
  const std::string pcap = TempPath("import.pcap"), tum = TempPath("import.tum"),
                    rec = TempPath("import.viwid");
  ASSERT_TRUE(testing::WritePcap(pcap, 1, c.records));
  {
    std::ofstream o(tum);
    for (int i = 0; i <= 10; ++i) o << std::to_string(1.7e9 + 0.05 * i) << " 0 0 0 0 0 0 1\n";
  }
  ASSERT_EQ(testing::Viwid({"import", "--odometry", tum, "--nexmon-pcap", pcap, "--nexmon-cores",
                            "0xf", "--nexmon-chip", "auto", "--output", rec}),
            0);
  io::RecordingReader reader;
  ASSERT_TRUE(reader.Open(rec));
  size_t csi = 0, odometry = 0;
  std::map<std::string, int> per_ap;
  v1::Envelope e;
  while (reader.Next(&e)) {
    if (e.has_csi()) {
      ++csi;
      ++per_ap[e.csi().transmitter_mac()];
      EXPECT_EQ(e.csi().num_rx(), 4u);
    }
    if (e.has_odometry()) ++odometry;
  }
  EXPECT_EQ(csi, c.records.size() / 4);
  EXPECT_EQ(odometry, 11u);
  EXPECT_EQ(per_ap.size(), 3u);
  EXPECT_EQ(per_ap["02:11:22:33:44:01"], 10);
  // A malformed mask is a usage error (exit 2), not a silent default.
  EXPECT_EQ(testing::Viwid({"import", "--odometry", tum, "--nexmon-pcap", pcap, "--nexmon-cores",
                            "0x0", "--output", rec}),
            2);
  for (const std::string& f : {pcap, tum, rec}) std::remove(f.c_str());
}

}  // namespace
}  // namespace viwid::tool
