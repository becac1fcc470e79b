// Structural checks of one CsiPacket and the calibrated channel matrix the
// estimators work on. Every reject has its PacketResult reason; nothing here
// trusts the packet.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "viwid/csi/calibration.h"
#include "viwid/csi/types.h"

namespace viwid::csi {

constexpr int kMaxRxAntennas = 16;
constexpr int kMaxTxStreams = 8;

// What the checks learned about a packet.
struct PacketInfo {
  int num_rx = 0;
  int num_tx = 0;
  int num_subcarriers = 0;
  Bandwidth bandwidth = Bandwidth::kUnknown;
  double center_frequency_hz = 0.0;
  // The packet's own list, or the standard table its size matches (data
  // tones, else every FFT bin) when the packet carries none.
  const std::vector<int>* subcarriers = nullptr;
};

// Checks, in this order: bandwidth known; num_rx == expected_rx and within
// 1..16, num_tx within 1..8 (kBadDimensions); h non-empty (kEmpty); h size
// N*M*S with N matching the subcarrier list (or a standard table), the list
// strictly ascending and within the bandwidth's FFT bins (kBadDimensions);
// RSSI and every value finite (kNonFinite); not all zero (kAllZero);
// centre frequency from the packet (finite, 1..10 GHz) or from the channel
// number (kUnknownChannel).
PacketResult CheckPacket(const CsiPacket& p, int expected_rx, PacketInfo* info);

// The calibrated channel of one checked packet as an M x (N*S) matrix,
// column s*N + n = subcarrier n of tx stream s. With nexmon_fix the lowest
// 20 MHz sub-band of 80 MHz CSI is sign-flipped back.
struct CsiMatrix {
  Eigen::MatrixXcf h;
  std::vector<int> subcarriers;  // N entries
  int num_tx = 1;
  Bandwidth bandwidth = Bandwidth::kUnknown;
  double center_frequency_hz = 0.0;
};
void BuildCsiMatrix(const CsiPacket& p, const PacketInfo& info, const Calibration* cal,
                    bool nexmon_fix, CsiMatrix* out);

// R_i = sum over subcarriers and tx streams of x x^H (M x M, Hermitian) of a
// checked packet, with the per-antenna calibration applied as D R D^H and a
// per-subcarrier one applied to the samples. Overwrites *r.
void PacketCovariance(const CsiPacket& p, const PacketInfo& info, const Calibration* cal,
                      Eigen::MatrixXcd* r);

}  // namespace viwid::csi
