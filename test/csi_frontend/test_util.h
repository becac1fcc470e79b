// Helpers shared by the CSI frontend tests.
#pragma once

#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "viwid/csi/frontend.h"
#include "viwid/sim/channel_sim.h"

namespace viwid::csi::testing {

inline double Deg(double rad) { return rad * 180.0 / kPi; }
inline double Rad(double deg) { return deg * kPi / 180.0; }
inline double AbsDiffDeg(double a, double b) { return std::abs(Deg(WrapAngle(a - b))); }

// Options that emit only on request and drop nothing for RSSI.
inline FrontendOptions OnDemand(Algorithm a = Algorithm::kPcab) {
  FrontendOptions o;
  o.algorithm = a;
  o.min_window_packets = 1;
  o.emit_rate_hz = 1e-3;
  o.window_s = 10.0;
  o.min_rssi_dbm = -200.0;
  return o;
}

// Bearing of a window of packets through a fresh frontend.
inline std::optional<Bearing> BearingOf(const std::vector<CsiPacket>& packets,
                                        const ArrayGeometry& array,
                                        FrontendOptions o = OnDemand(),
                                        std::optional<Calibration> cal = std::nullopt) {
  Frontend f(o, array, cal);
  for (const CsiPacket& p : packets) {
    if (f.AddPacket(p).result != PacketResult::kAccepted) return std::nullopt;
  }
  return f.EstimateNow(packets.front().transmitter);
}

// One plane-wave path from azimuth az.
inline sim::PathSet SinglePath(double az, double delay_s = 30e-9) {
  sim::PathSet s;
  sim::Path p;
  p.azimuth_rad = az;
  p.delay_s = delay_s;
  p.gain = std::polar(1e-3, 0.3);
  p.direct = true;
  s.paths.push_back(p);
  return s;
}

}  // namespace viwid::csi::testing
