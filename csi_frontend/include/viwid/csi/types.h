// Plain value types of the CSI frontend. No ZeroMQ, no protobuf: the daemon
// translates viwid.v1.CsiPacket into CsiPacket and Bearing back.
#pragma once

#include <complex>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace viwid::csi {

enum class Bandwidth { kUnknown, k20MHz, k40MHz, k80MHz };

// One packet's channel. h holds num_subcarriers x num_rx x num_tx values,
// subcarrier-major, then rx, then tx: h[(n * num_rx + m) * num_tx + s]
// (the wire order of viwid.v1.CsiPacket.csi).
struct CsiPacket {
  int64_t t_ns = 0;
  std::string transmitter;        // AP identity (MAC or imported id)
  int channel = 0;                // 802.11 channel number
  Bandwidth bandwidth = Bandwidth::kUnknown;
  double center_frequency_hz = 0; // 0 = derive from channel
  int num_rx = 0;
  int num_tx = 0;
  std::vector<int> subcarriers;   // subcarrier indices (k: f_c + k * 312.5 kHz)
  std::vector<std::complex<float>> h;
  double rssi_dbm = 0.0;
};

// One emitted bearing: the AP's direction in the ARRAY frame.
struct Bearing {
  int64_t t_ns = 0;
  std::string transmitter;
  double azimuth_rad = 0.0;       // counter-clockwise from array +x, (-pi, pi]
  double quality = 0.0;           // lambda1 / sum(lambda), 0..1
  int packet_count = 0;
  bool front_back_ambiguous = false;
  double rssi_dbm = 0.0;          // mean RSSI of the window's packets
};

// Why a packet was not used.
enum class PacketResult {
  kAccepted,
  kLowRssi,
  kBadDimensions,
  kEmpty,
  kAllZero,
  kNonFinite,
  kUnknownBandwidth,
  kUnknownChannel,
  kTimestampNotIncreasing,
  kTooManyTransmitters,
};
constexpr size_t kNumPacketResults = 10;  // number of PacketResult values
const char* ToString(PacketResult r);

}  // namespace viwid::csi
