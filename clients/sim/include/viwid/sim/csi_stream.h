// Raw CSI for a simulated run, generated one packet at a time (a 23-minute
// run at 4 APs × 100 packets/s is ~550k packets, gigabytes as a whole: it is
// never held in memory).
//
// Per packet of AP a at time t: the truth pose at t and the mounting give
// the array pose; the channel is the direct path plus first-order image
// sources in the outer walls, floor, ceiling and every interior wall whose
// specular point lies on the wall (viwid_channel_sim's geometric mode), with
// interior walls attenuating the legs that cross them; a random NLOS stretch
// of the run attenuates the direct path. The reported RSSI follows the run's
// RSSI model (path loss, walls, NLOS, the same shadowing field, per-packet
// fading); SNR = RSSI − noise floor; packets under the receiver sensitivity
// are not received.
//
// inject_bearing_errors (default on): the array is turned by the run's
// bearing error at the nearest bearing of that AP (within
// max_injection_gap_s), so the CSI carries the DESIGN §6 error statistics
// (bias, correlated bad stretches) on top of what multipath does to the
// frontend. Off: only the physical multipath makes errors.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <vector>

#include "viwid/csi/array_geometry.h"
#include "viwid/csi/types.h"
#include "viwid/sim/channel_sim.h"
#include "viwid/sim/rssi_model.h"
#include "viwid/sim/scenario.h"

namespace viwid::sim {

struct CsiStreamOptions {
  double packet_rate_hz = 100.0;  // per AP
  double packet_jitter = 0.3;     // interval = 1/rate · (1 ± jitter), uniform
  int channel = 42;               // 5210 MHz, 80 MHz
  csi::Bandwidth bandwidth = csi::Bandwidth::k80MHz;
  int num_tx = 1;
  int linear_num_antennas = 4;  // linear array: λ/2 spacing at the channel
  double ceiling_height_m = 3.0;
  double wall_reflection_amplitude = 0.4;
  double floor_reflection_amplitude = 0.3;
  // Interior walls reflecting at a packet: the ones with the shortest image
  // paths (the strongest), at most this many. Each path costs one complex
  // exponential per subcarrier and antenna.
  int max_interior_reflections = 4;
  double noise_floor_dbm = -92.0;
  double min_rssi_dbm = -90.0;   // receiver sensitivity
  double fading_sigma_db = 3.0;  // per packet
  bool inject_bearing_errors = true;
  double max_injection_gap_s = 0.25;
  Impairments impairments;  // random common phase and STO by default
};

struct CsiPacketInfo {
  int ap_index = 0;
  double true_azimuth_rad = 0.0;    // array frame, exact
  double injected_error_rad = 0.0;  // rotation applied (0 when not injected)
  double snr_db = 0.0;
  int walls_crossed = 0;
  bool nlos = false;
  int num_paths = 0;
};

// Pull-style generator: packets of all APs in time order.
class CsiStream {
 public:
  // Throws std::invalid_argument on bad options (rate, channel, antennas).
  // `run` must outlive the stream.
  CsiStream(const SimulatedRun& run, const CsiStreamOptions& options);
  ~CsiStream();
  CsiStream(const CsiStream&) = delete;
  CsiStream& operator=(const CsiStream&) = delete;

  // The next packet; false at the end of the run.
  bool Next(csi::CsiPacket* packet, CsiPacketInfo* info);

  uint64_t packets() const { return packets_; }
  uint64_t below_sensitivity() const { return below_sensitivity_; }
  const csi::ArrayGeometry& array() const { return array_; }

 private:
  struct ApState;
  bool Generate(ApState& ap, int64_t t_ns, csi::CsiPacket* packet, CsiPacketInfo* info);

  const SimulatedRun& run_;
  CsiStreamOptions options_;
  csi::ArrayGeometry array_;
  double fc_ = 0.0;
  std::vector<std::unique_ptr<ApState>> aps_;
  int64_t end_ns_ = 0;
  uint64_t packets_ = 0;
  uint64_t below_sensitivity_ = 0;
};

// Push-style: calls emit for every packet in time order until it returns
// false. Returns the number of packets emitted.
uint64_t StreamCsi(const SimulatedRun& run, const CsiStreamOptions& options,
                   const std::function<bool(const csi::CsiPacket&, const CsiPacketInfo&)>& emit);

}  // namespace viwid::sim
