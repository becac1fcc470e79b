// Writes the seed corpus of every fuzz target: real inputs made by the
// project's own writers from a simulated run (the daemon tests' feed), so the
// fuzzers start from messages and files the parsers actually accept.
//
//   fuzz_seeds OUT_DIR      writes OUT_DIR/<target>/seed_<n> (directories created)
#include <sys/stat.h>

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "nexmon_test_frames.h"
#include "npy_test_util.h"
#include "npz_frames.h"
#include "sim_feed.h"
#include "viwid/daemon/counters.h"
#include "viwid/daemon/pipeline.h"
#include "viwid/daemon/pipeline_options.h"
#include "viwid/daemon/translate.h"
#include "viwid/io/config.h"
#include "viwid/io/map_file.h"
#include "viwid/io/recording.h"
#include "viwid/tool/ap_map_io.h"
#include "viwid/tool/tum.h"

namespace {

namespace dt = viwid::daemon::testing;
using viwid::tool::testing::Bytes;
using viwid::tool::testing::MakeNpy;

class SeedWriter {
 public:
  explicit SeedWriter(std::string root) : root_(std::move(root)) { mkdir(root_.c_str(), 0755); }

  void Write(const std::string& target, const std::string& bytes) {
    const std::string dir = root_ + "/" + target;
    mkdir(dir.c_str(), 0755);
    const std::string path = dir + "/seed_" + std::to_string(count_[target]++);
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) {
      std::cerr << "fuzz_seeds: cannot write " << path << "\n";
      ok_ = false;
    }
  }
  bool ok() const { return ok_; }

 private:
  std::string root_;
  std::map<std::string, int> count_;
  bool ok_ = true;
};

// [uint16 length][bytes] frames, the input format of fuzz_pipeline.
std::string Frames(const std::vector<viwid::v1::Envelope>& envelopes, size_t first, size_t n) {
  std::string out;
  for (size_t i = first; i < envelopes.size() && i < first + n; ++i) {
    const std::string b = envelopes[i].SerializeAsString();
    if (b.size() > 0xffff) continue;
    out += static_cast<char>(b.size() & 0xff);
    out += static_cast<char>(b.size() >> 8);
    out += b;
  }
  return out;
}

const viwid::v1::Envelope* FirstOf(const std::vector<viwid::v1::Envelope>& envs,
                                   viwid::v1::Envelope::PayloadCase which) {
  for (const auto& e : envs) {
    if (e.payload_case() == which) return &e;
  }
  return nullptr;
}

void Messages(const dt::Feed& bearings, const dt::Feed& csi, SeedWriter* w) {
  using E = viwid::v1::Envelope;
  for (auto which : {E::kOdometry, E::kBearing}) {
    if (const E* e = FirstOf(bearings.envelopes, which))
      w->Write("envelope", e->SerializeAsString());
  }
  if (const E* e = FirstOf(csi.envelopes, E::kCsi)) w->Write("envelope", e->SerializeAsString());
  w->Write("pipeline", Frames(bearings.envelopes, 0, 150));
  w->Write("pipeline", Frames(csi.envelopes, 0, 40));
}

void Recordings(const dt::Feed& bearings, const dt::Feed& csi, SeedWriter* w) {
  for (const dt::Feed* feed : {&bearings, &csi}) {
    std::ostringstream out;
    viwid::io::RecordingWriter writer;
    std::string error;
    viwid::v1::RecordingHeader header;
    header.set_description("fuzz seed");
    writer.Open(&out, header, &error);
    for (size_t i = 0; i < feed->envelopes.size() && i < 12; ++i) {
      writer.Append(feed->envelopes[i], &error);
    }
    writer.Close(&error);
    w->Write("recording", out.str());
  }
}

viwid::v1::ApMap EstimatedMap(const dt::Feed& feed) {
  viwid::daemon::PipelineOptions options;
  std::string error;
  viwid::v1::DaemonConfig config;
  viwid::io::ParseDaemonConfig(dt::MatchingConfigText(feed.run), "seed", &config, &error);
  viwid::daemon::MakePipelineOptions(config, &options, &error);
  viwid::daemon::DaemonCounters counters;
  auto pipeline = viwid::daemon::Pipeline::Create(options, &counters, &error);
  viwid::daemon::PipelineOutput out;
  for (const auto& e : feed.envelopes) {
    out.Clear();
    pipeline->Process(e, &out);
  }
  pipeline->Flush(&out);
  viwid::v1::ApMap map;
  viwid::daemon::ToProto(pipeline->ApMap(), pipeline->last_sensor_time_ns(), &map);
  return map;
}

void Files(const dt::Feed& feed, SeedWriter* w) {
  w->Write("config", viwid::io::ConfigToText(viwid::io::DefaultDaemonConfig()));
  w->Write("config", dt::MatchingConfigText(feed.run));

  const viwid::v1::ApMap map = EstimatedMap(feed);
  viwid::v1::MapFile file;
  *file.mutable_map() = map;
  w->Write("map_file", viwid::io::EncodeMapFile(file));
  w->Write("map_file", file.SerializeAsString());  // payload only: fuzz_map_file adds the header
  w->Write("ap_csv", viwid::tool::FormatApCsv(viwid::tool::ApPositions(map)));
  w->Write("ap_csv", "ap_id,x,y,z,comment\n# truth\naa:bb:cc:dd:ee:01,1.5,-2.25,2.5,x\nap2,0,0,0\n");

  viwid::tool::Trajectory odometry;
  for (const auto& [t_ns, pose] : feed.odometry) {
    odometry.push_back({t_ns, pose});
    if (odometry.size() == 40) break;
  }
  w->Write("tum", viwid::tool::FormatTum(odometry));

  std::string csv = "t,ap_id,bearing_rad,rssi_dbm\n# from the simulated run\n";
  int rows = 0;
  for (const auto& e : feed.envelopes) {
    if (!e.has_bearing() || ++rows > 30) continue;
    char line[200];
    std::snprintf(line, sizeof(line), "%s,%s,%.6f,%.1f\n",
                  viwid::tool::FormatNsAsSeconds(e.bearing().timestamp_ns()).c_str(),
                  e.bearing().ap_mac().c_str(), e.bearing().azimuth_rad(), e.bearing().rssi_dbm());
    csv += line;
  }
  w->Write("bearings_csv", csv);
}

// WiROS-style CSI arrays: H [packets, 52, 4] complex64 from the synthesized
// CSI packets, rssi, t in seconds, mac, chan.
void Npy(const dt::Feed& csi, SeedWriter* w) {
  std::vector<float> h;
  std::vector<double> rssi, t;
  for (const auto& e : csi.envelopes) {
    if (!e.has_csi() || e.csi().num_tx() != 1 || e.csi().csi_size() != 2 * 52 * 4) continue;
    // The wire layout is [n][m][s] (re, im): exactly C order of [52, 4] complex64.
    h.insert(h.end(), e.csi().csi().begin(), e.csi().csi().end());
    rssi.push_back(e.csi().rssi_dbm());
    t.push_back(static_cast<double>(e.csi().timestamp_ns()) * 1e-9);
    if (t.size() == 3) break;
  }
  std::map<std::string, std::string> members;
  members["H"] = MakeNpy("<c8", {t.size(), 52, 4}, Bytes(h));
  members["rssi"] = MakeNpy("<f8", {t.size()}, Bytes(rssi));
  members["t"] = MakeNpy("<f8", {t.size()}, Bytes(t));
  members["mac"] = MakeNpy("|S17", {}, "aa:bb:cc:dd:ee:01");
  members["chan"] = MakeNpy("<i8", {}, Bytes(std::vector<int64_t>{36}));
  w->Write("npz_csi", viwid::fuzz::JoinNpzFrames(members));
  for (const auto& [key, bytes] : members) w->Write("npy", bytes);
  w->Write("npy", MakeNpy("<U4", {2},
                          Bytes(std::vector<uint32_t>{'a', 'b', 'c', 'd', 'e', 'f', 'g', 'h'})));
  w->Write("npy", MakeNpy("<u2", {2, 2}, Bytes(std::vector<uint16_t>{1, 2, 3, 4})));
  w->Write("npy", MakeNpy("|b1", {3}, std::string("\x01\x00\x01", 3)));
}

// fuzz_nexmon: [options][uint16 length][bytes]...; the four cores of one
// packet as UDP payloads (int16 and packed float), and wrapped in Ethernet.
void Nexmon(SeedWriter* w) {
  namespace nt = viwid::tool::testing;
  for (const auto& [chip, options] : {std::pair<uint16_t, uint8_t>{101, 0x00},
                                      std::pair<uint16_t, uint8_t>{106, 0x00},
                                      std::pair<uint16_t, uint8_t>{106, 0x08}}) {
    std::string seed(1, static_cast<char>(options));
    for (int core = 0; core < 4; ++core) {
      nt::FrameHeader h;
      h.core = core;
      h.chip = chip;
      h.chanspec = nt::Chanspec(36, 20);
      std::vector<uint32_t> words;
      for (int i = 0; i < 64; ++i) {
        words.push_back(chip == 101 ? nt::PackInt16(i - 32, 5 * core)
                                    : nt::PackFloat(i - 32.0, 5.0 * core, 12, 6));
      }
      nt::ByteVec frame = nt::FrameBytes(h, words);
      if (options & 0x08) frame = nt::Ethernet(nt::Ipv4Udp(frame));
      seed.push_back(static_cast<char>(frame.size() & 0xff));
      seed.push_back(static_cast<char>(frame.size() >> 8));
      seed.append(frame.begin(), frame.end());
    }
    w->Write("nexmon", seed);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_seeds OUT_DIR\n";
    return 2;
  }
  dt::FeedOptions options;
  options.duration_s = 20.0;
  const dt::Feed bearings = dt::MakeFeed(options);
  options.csi = true;
  options.duration_s = 2.0;
  const dt::Feed csi = dt::MakeFeed(options);

  SeedWriter w(argv[1]);
  Messages(bearings, csi, &w);
  Recordings(bearings, csi, &w);
  Files(bearings, &w);
  Npy(csi, &w);
  Nexmon(&w);
  return w.ok() ? 0 : 1;
}
