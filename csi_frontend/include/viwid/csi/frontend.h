// The CSI frontend: raw packets in, bearings out, per transmitter.
//
//   Frontend f(options, ArrayGeometry::Square19mm(), calibration);
//   AddResult r = f.AddPacket(packet);   // r.result: accepted or why not
//   if (r.bearing) publish(*r.bearing);
//
// Per packet only the transmitter's window covariance is updated; the
// algorithm (PCAB by default) runs when a bearing is due (emit_rate_hz per
// transmitter). Not thread-safe: one thread feeds one Frontend.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>

#include "viwid/csi/array_geometry.h"
#include "viwid/csi/bearing_estimator.h"
#include "viwid/csi/calibration.h"
#include "viwid/csi/types.h"

namespace viwid::csi {

enum class TimestampRule {
  kWindowCenter,  // midpoint of the first and the last packet of the window
  kLastPacket,    // the newest packet's time
};

struct FrontendOptions {
  Algorithm algorithm = Algorithm::kPcab;
  double window_s = 0.5;            // covariance window per transmitter
  int max_window_packets = 256;     // window also bounded in packets
  int min_window_packets = 3;       // fewer: no bearing
  double emit_rate_hz = 10.0;       // bearings per transmitter per second; <= 0: every packet
  double min_rssi_dbm = -65.0;      // RSSI filter
  TimestampRule timestamp = TimestampRule::kWindowCenter;
  bool nexmon_subband_fix = false;  // 80 MHz nexmon sign flip (see subcarriers.h)
  int max_transmitters = 256;       // bound on per-transmitter state
  // When the table is full, a transmitter silent this long (sensor time) is
  // dropped to make room for a new one; else the least recently heard one
  // that has not yet reached a bearing (min_window_packets) is evicted; else
  // the new one is rejected (kTooManyTransmitters).
  double transmitter_idle_s = 10.0;
  // The running covariance sum is recomputed from the window's packets after
  // this many updates, so float round-off of add/subtract cannot accumulate.
  int recompute_every = 1024;
  EstimatorOptions estimator;
};

// "" if usable, else what is wrong.
std::string ValidateFrontendOptions(const FrontendOptions& o);

struct FrontendCounters {
  uint64_t packets = 0;          // every AddPacket call
  uint64_t accepted = 0;
  uint64_t bearings = 0;         // emitted
  uint64_t no_estimate = 0;      // due, but the window gave no bearing
  uint64_t window_resets = 0;    // channel / bandwidth of a transmitter changed
  uint64_t transmitters_dropped = 0;  // idle ones dropped to make room
  uint64_t transmitters_evicted = 0;  // ones without a bearing yet evicted to make room
  std::array<uint64_t, kNumPacketResults> by_result{};  // index: PacketResult
  uint64_t count(PacketResult r) const { return by_result[static_cast<size_t>(r)]; }
};

struct AddResult {
  PacketResult result = PacketResult::kAccepted;
  std::optional<Bearing> bearing;
};

class Frontend {
 public:
  // Throws std::invalid_argument if ValidateFrontendOptions fails or the
  // calibration's antenna count differs from the array's.
  Frontend(FrontendOptions options, ArrayGeometry array,
           std::optional<Calibration> calibration = std::nullopt);
  ~Frontend();
  Frontend(Frontend&&) noexcept;
  Frontend& operator=(Frontend&&) noexcept;

  AddResult AddPacket(const CsiPacket& packet);

  // A bearing from the transmitter's current window now, ignoring the emit
  // rate (but not min_window_packets). Changes no state except counters.
  std::optional<Bearing> EstimateNow(const std::string& transmitter);

  const FrontendCounters& counters() const { return counters_; }
  size_t num_transmitters() const;
  const FrontendOptions& options() const { return options_; }
  const ArrayGeometry& array() const { return array_; }
  void Reset();  // forget every transmitter (counters stay)

 private:
  struct Transmitter;
  std::optional<Bearing> Emit(const std::string& id, Transmitter& tx);
  Transmitter* FindOrCreate(const std::string& id, int64_t t_ns, PacketResult* why);

  FrontendOptions options_;
  ArrayGeometry array_;
  std::optional<Calibration> calibration_;
  std::unique_ptr<BearingEstimator> estimator_;
  std::unordered_map<std::string, std::unique_ptr<Transmitter>> transmitters_;
  FrontendCounters counters_;
  Eigen::MatrixXcd packet_r_;  // R_i of the packet being added (reused buffer)
};

}  // namespace viwid::csi
