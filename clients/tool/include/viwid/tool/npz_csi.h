// Raw CSI from numpy .npz files as WiROS writes them: arrays
//   H     complex [packets, subcarriers, rx, tx] (or [packets, subcarriers, rx]: tx = 1)
//   rssi  [packets] dBm
//   t     [packets] seconds (float) — or integer nanoseconds when the dtype is integer
// and, when present, per-file or per-packet metadata: `mac` (string),
// `chan`/`channel` (802.11 channel number), `bw` (MHz: 20, 40, 80). Options
// given on the command line override the file. The subcarrier layout follows
// from the subcarrier count: 52/108/234 = 802.11ac data tones at 20/40/80 MHz,
// 64/128/256 = every FFT bin (nexmon's layout).
#pragma once

#include <string>
#include <vector>

#include "viwid/v1/sensors.pb.h"

namespace viwid::tool {

struct NpzCsiOptions {
  std::string ap_id;      // "" = the file's `mac`, else the file name's stem
  int channel = 0;        // 0 = the file's `chan`/`channel`
  int bandwidth_mhz = 0;  // 0 = the file's `bw`, else inferred from the subcarrier count
  std::string receiver_id;
};

struct NpzCsiReport {
  size_t packets = 0;
  size_t out_of_order = 0;  // packets whose time was below the previous packet's
  size_t first_out_of_order_packet = 0;
  size_t rejected = 0;         // packets the input validators refused (skipped)
  std::string first_rejected;  // "FILE: packet I: reason in field"
};

// 20/40/80 -> the wire's bandwidth; BANDWIDTH_UNSPECIFIED for anything else.
v1::Bandwidth BandwidthOfMhz(int mhz);

// Reads one file into validated packets, sorted by time (stable). Packets the
// validators refuse (e.g. all-zero CSI) are skipped and counted. Throws
// InputError naming the file (and the packet index) for structural defects:
// missing arrays, wrong shapes or dtypes, bad times, no channel.
std::vector<v1::CsiPacket> ReadNpzCsi(const std::string& path, const NpzCsiOptions& options,
                                      NpzCsiReport* report = nullptr);

}  // namespace viwid::tool
