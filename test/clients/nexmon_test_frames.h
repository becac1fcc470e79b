// nexmon_csi frames built byte by byte from the documented layout (nexmon_csi
// README and csi_extractor.c's struct csi_udp_frame), the link-layer
// headers tcpdump captures them in, pcap files written through libpcap's
// dump API, and a scene whose CSI (clients/channel_sim) they carry. Shared
// by the frame, pcap and bridge tests.
#pragma once

#include <pcap/pcap.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "viwid/csi/array_geometry.h"
#include "viwid/sim/channel_sim.h"
#include "viwid/tool/nexmon_frame.h"

namespace viwid::tool::testing {

using ByteVec = std::vector<uint8_t>;

inline void PutLe16(ByteVec* b, uint16_t v) {
  b->push_back(static_cast<uint8_t>(v & 0xff));
  b->push_back(static_cast<uint8_t>(v >> 8));
}
inline void PutLe32(ByteVec* b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b->push_back(static_cast<uint8_t>(v >> (8 * i)));
}
inline void PutBe16(ByteVec* b, uint16_t v) {
  b->push_back(static_cast<uint8_t>(v >> 8));
  b->push_back(static_cast<uint8_t>(v & 0xff));
}

struct FrameHeader {
  uint16_t magic = 0x1111;
  int8_t rssi = -45;
  uint8_t frame_control = 0x88;
  std::array<uint8_t, 6> mac{0x02, 0x11, 0x22, 0x33, 0x44, 0x01};
  uint16_t sequence_control = 0x1230;
  int core = 0;
  int stream = 0;
  uint16_t chanspec = 0;
  uint16_t chip = 106;
};

// chanspec: centre channel, bandwidth bits 11..13 (20: 2, 40: 3, 80: 4),
// band bits 14..15 (2.4 GHz 0, 5 GHz 3).
inline uint16_t Chanspec(int channel, int bandwidth_mhz) {
  const int bw = bandwidth_mhz == 20 ? 2 : bandwidth_mhz == 40 ? 3 : 4;
  const int band = channel <= 14 ? 0 : 3;
  return static_cast<uint16_t>(channel | (bw << 11) | (band << 14));
}

// firmware_version.h's CHIP_VER_* numbers.
inline uint16_t ChipField(NexmonChip c) {
  switch (c) {
    case NexmonChip::kBcm4339:
      return 1;
    case NexmonChip::kBcm4358:
      return 3;
    case NexmonChip::kBcm43455c0:
      return 101;
    default:
      return 106;
  }
}

inline ByteVec FrameBytes(const FrameHeader& h, const std::vector<uint32_t>& words) {
  ByteVec b;
  PutLe16(&b, h.magic);
  b.push_back(static_cast<uint8_t>(h.rssi));
  b.push_back(h.frame_control);
  b.insert(b.end(), h.mac.begin(), h.mac.end());
  PutLe16(&b, h.sequence_control);
  PutLe16(&b, static_cast<uint16_t>((h.core & 7) | ((h.stream & 7) << 3)));
  PutLe16(&b, h.chanspec);
  PutLe16(&b, h.chip);
  for (uint32_t w : words) PutLe32(&b, w);
  return b;
}

// int16 real in the low half-word (first in memory), int16 imaginary above.
inline uint32_t PackInt16(int re, int im) {
  return static_cast<uint32_t>(static_cast<uint16_t>(static_cast<int16_t>(re))) |
         (static_cast<uint32_t>(static_cast<uint16_t>(static_cast<int16_t>(im))) << 16);
}

// The packed float word: sign_re, mantissa_re (M-1 bits), sign_im,
// mantissa_im (M-1 bits), exponent (E bits, two's complement); the smallest
// exponent whose mantissas fit.
inline uint32_t PackFloat(double re, double im, int m_bits, int e_bits) {
  const double max_mantissa = (1 << (m_bits - 1)) - 1;
  const double a = std::max(std::abs(re), std::abs(im));
  int e = a > 0 ? static_cast<int>(std::ceil(std::log2(a / max_mantissa))) : 0;
  e = std::clamp(e, -(1 << (e_bits - 1)), (1 << (e_bits - 1)) - 1);
  const auto mant = [&](double v) {
    return static_cast<uint32_t>(std::min(max_mantissa, std::round(std::abs(v) / std::ldexp(1.0, e))));
  };
  uint32_t w = static_cast<uint32_t>(e) & ((1u << e_bits) - 1u);
  w |= mant(im) << e_bits;
  if (im < 0) w |= 1u << (e_bits + m_bits - 1);
  w |= mant(re) << (e_bits + m_bits);
  if (re < 0) w |= 1u << (e_bits + 2 * m_bits - 1);
  return w;
}

inline uint32_t PackWord(NexmonChip chip, std::complex<double> v) {
  switch (chip) {
    case NexmonChip::kBcm4339:
    case NexmonChip::kBcm43455c0:
      return PackInt16(static_cast<int>(std::lround(v.real())),
                       static_cast<int>(std::lround(v.imag())));
    case NexmonChip::kBcm4358:
      return PackFloat(v.real(), v.imag(), 9, 5);
    default:
      return PackFloat(v.real(), v.imag(), 12, 6);
  }
}

// One frame per rx antenna m (core m) and tx stream s of a full-FFT
// channel_sim packet (h over k = -N/2..N/2-1): the bins in FFT order, the
// packet scaled to a largest component of 4000 (the int16 chips' range,
// used for all so the quantization is comparable).
inline std::vector<ByteVec> PacketFrames(const csi::CsiPacket& p, NexmonChip chip, FrameHeader h,
                                       int bandwidth_mhz) {
  const size_t n = p.subcarriers.size();
  double peak = 0;
  for (const auto& v : p.h) peak = std::max({peak, std::abs(double{v.real()}), std::abs(double{v.imag()})});
  const double scale = peak > 0 ? 4000.0 / peak : 1.0;
  h.chanspec = Chanspec(p.channel, bandwidth_mhz);
  h.chip = ChipField(chip);
  std::vector<ByteVec> frames;
  for (int m = 0; m < p.num_rx; ++m) {
    for (int s = 0; s < p.num_tx; ++s) {
      std::vector<uint32_t> words(n);
      for (size_t i = 0; i < n; ++i) {
        const int k = p.subcarriers[i];
        const size_t bin = static_cast<size_t>(k < 0 ? k + static_cast<int>(n) : k);
        const std::complex<float> v =
            p.h[(i * static_cast<size_t>(p.num_rx) + static_cast<size_t>(m)) *
                    static_cast<size_t>(p.num_tx) +
                static_cast<size_t>(s)];
        words[bin] = PackWord(chip, std::complex<double>(v) * scale);
      }
      h.core = m;
      h.stream = s;
      frames.push_back(FrameBytes(h, words));
    }
  }
  return frames;
}

// ---- Link layers as tcpdump captures them -----------------------------------

// IPv4 10.10.10.10 -> 255.255.255.255, UDP 5500 -> port (the extractor's).
inline ByteVec Ipv4Udp(const ByteVec& payload, uint16_t port = 5500) {
  ByteVec b;
  const size_t total = 20 + 8 + payload.size();
  b.push_back(0x45);
  b.push_back(0);
  PutBe16(&b, static_cast<uint16_t>(total));
  PutBe16(&b, 0);       // id
  PutBe16(&b, 0x4000);  // don't fragment
  b.push_back(64);
  b.push_back(17);
  PutBe16(&b, 0);  // checksum (not checked)
  for (uint8_t v : {10, 10, 10, 10, 255, 255, 255, 255}) b.push_back(v);
  PutBe16(&b, 5500);
  PutBe16(&b, port);
  PutBe16(&b, static_cast<uint16_t>(8 + payload.size()));
  PutBe16(&b, 0);
  b.insert(b.end(), payload.begin(), payload.end());
  return b;
}

inline ByteVec Ethernet(const ByteVec& ip, uint16_t ether_type = 0x0800) {
  ByteVec b(12, 0xff);  // broadcast destination; source
  for (size_t i = 6; i < 12; ++i) b[i] = 0x02;
  PutBe16(&b, ether_type);
  b.insert(b.end(), ip.begin(), ip.end());
  return b;
}

inline ByteVec LinuxCooked(const ByteVec& ip) {
  ByteVec b;
  PutBe16(&b, 1);  // broadcast to us
  PutBe16(&b, 1);  // ARPHRD_ETHER
  PutBe16(&b, 6);
  for (int i = 0; i < 8; ++i) b.push_back(i < 6 ? 0x02 : 0);
  PutBe16(&b, 0x0800);
  b.insert(b.end(), ip.begin(), ip.end());
  return b;
}

struct PcapRecord {
  int64_t t_ns = 0;
  ByteVec bytes;
};

// Writes the records with libpcap's dump API (nanosecond time stamps);
// records longer than snaplen are cut, as tcpdump -s does.
inline bool WritePcap(const std::string& path, int link_type, const std::vector<PcapRecord>& records,
                      int snaplen = 262144) {
  pcap_t* dead = pcap_open_dead_with_tstamp_precision(link_type, snaplen, PCAP_TSTAMP_PRECISION_NANO);
  if (!dead) return false;
  pcap_dumper_t* dumper = pcap_dump_open(dead, path.c_str());
  if (!dumper) {
    pcap_close(dead);
    return false;
  }
  for (const PcapRecord& r : records) {
    pcap_pkthdr h{};
    h.ts.tv_sec = static_cast<time_t>(r.t_ns / 1'000'000'000);
    h.ts.tv_usec = static_cast<suseconds_t>(r.t_ns % 1'000'000'000);
    h.len = static_cast<bpf_u_int32>(r.bytes.size());
    h.caplen = std::min<bpf_u_int32>(h.len, static_cast<bpf_u_int32>(snaplen));
    pcap_dump(reinterpret_cast<u_char*>(dumper), &h, r.bytes.data());
  }
  pcap_dump_close(dumper);
  pcap_close(dead);
  return true;
}

// ---- A scene with known geometry ---------------------------------------------

// The 19 mm square array (four cores: core m = antenna m) driving a slow
// circle inside a 16 x 16 x 3 m room with three APs; CSI from image-source
// multipath at 25 dB SNR with random per-packet phase and sampling offsets,
// and at 80 MHz nexmon's sign-flipped lowest sub-band.
class NexmonScene {
 public:
  explicit NexmonScene(int bandwidth_mhz, uint64_t seed = 1) : rng_(seed) {
    scene_.reflectors = sim::BoxRoom(-8, -8, 8, 8, 0, 3);
    sim::RadioConfig radio;
    radio.full_fft = true;
    radio.channel = bandwidth_mhz == 20 ? 36 : bandwidth_mhz == 40 ? 38 : 42;
    radio.bandwidth = bandwidth_mhz == 20   ? csi::Bandwidth::k20MHz
                      : bandwidth_mhz == 40 ? csi::Bandwidth::k40MHz
                                            : csi::Bandwidth::k80MHz;
    sim::Impairments imp;
    imp.nexmon_subband_flip = bandwidth_mhz == 80;
    simulator_ = std::make_unique<sim::ChannelSimulator>(radio, imp);
    aps_ = {{5.0, 3.0, 2.2}, {-4.0, 4.5, 2.0}, {0.5, -5.5, 2.4}};
  }

  size_t num_aps() const { return aps_.size(); }
  std::array<uint8_t, 6> Mac(size_t ap) const {
    return {0x02, 0x11, 0x22, 0x33, 0x44, static_cast<uint8_t>(ap + 1)};
  }
  std::string MacString(size_t ap) const {
    NexmonFrame f;
    f.mac = Mac(ap);
    return f.MacString();
  }
  // The array's pose at s seconds: a circle of radius 1.5 m at 0.3 m/s,
  // facing along its direction of travel.
  Eigen::Isometry3d PoseAt(double s) const {
    const double a = 0.2 * s;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = Eigen::Vector3d(1.5 * std::cos(a), 1.5 * std::sin(a), 1.0);
    t.linear() = Eigen::AngleAxisd(a + csi::kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return t;
  }
  double TrueAzimuth(size_t ap, double s) const { return sim::TrueAzimuth(PoseAt(s), aps_[ap]); }

  // The full-FFT packet of AP `ap` at s seconds.
  csi::CsiPacket Packet(size_t ap, double s) {
    const sim::PathSet paths =
        sim::GeometricPaths(array_, PoseAt(s), aps_[ap], scene_, simulator_->center_frequency_hz());
    return simulator_->Packet(array_, paths, 25.0, static_cast<int64_t>(s * 1e9), rng_);
  }

  const csi::ArrayGeometry& array() const { return array_; }

 private:
  csi::ArrayGeometry array_ = csi::ArrayGeometry::Square19mm();
  sim::Scene scene_;
  std::unique_ptr<sim::ChannelSimulator> simulator_;
  std::vector<Eigen::Vector3d> aps_;
  std::mt19937_64 rng_;
};

}  // namespace viwid::tool::testing
