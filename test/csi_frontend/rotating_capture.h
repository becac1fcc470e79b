// A capture as the issue describes it: CSI from one AP received by an array
// whose robot turns on the spot (the AP's bearing sweeps the full circle),
// 80 MHz, 234 tones, light multipath (3..6 reflections at 0.1..0.3 of the
// direct path that turn with it, re-drawn every 0.5 s), 20 dB SNR, random
// common phase and STO per packet. The CSI rows are in the order of
// `wired` (the hardware's real antenna order); the truth is the direction of
// the AP in the array frame at each packet.
#pragma once

#include <random>
#include <vector>

#include "viwid/csi/calibration_estimate.h"
#include "viwid/csi/frontend.h"
#include "viwid/sim/channel_sim.h"

namespace viwid::csi::testing {

inline std::vector<CalibrationSample> RotatingCapture(const ArrayGeometry& wired, int packets,
                                                      uint64_t seed,
                                                      double sweep_rad = 2.0 * kPi) {
  std::mt19937_64 rng(seed);
  sim::RadioConfig radio;  // channel 42, 80 MHz, 234 data tones
  const sim::ChannelSimulator simulator(radio, sim::Impairments{});
  sim::MultipathOptions mp;
  mp.min_rel_amplitude = 0.1;
  mp.max_rel_amplitude = 0.3;
  const double rate_hz = 100.0;
  const int block = 50;
  std::vector<CalibrationSample> out;
  sim::PathSet relative;
  for (int i = 0; i < packets; ++i) {
    if (i % block == 0) relative = sim::RandomMultipath(0.0, mp, rng);
    const double truth = WrapAngle(sweep_rad * i / packets);
    sim::PathSet paths = relative;
    for (sim::Path& p : paths.paths) p.azimuth_rad = WrapAngle(p.azimuth_rad + truth);
    // A little motion within the block so reflections change their phases.
    paths = sim::TranslatePaths(paths, Eigen::Vector3d(0.003 * (i % block), 0.0, 0.0));
    CalibrationSample s;
    s.packet = simulator.Packet(wired, paths, 20.0,
                                static_cast<int64_t>(1e9 + i * (1e9 / rate_hz)), rng);
    s.true_azimuth_rad = truth;
    out.push_back(std::move(s));
  }
  return out;
}

// Frontend options as the daemon's defaults, every RSSI accepted.
inline FrontendOptions CaptureOptions() {
  FrontendOptions o;
  o.min_rssi_dbm = -200.0;
  return o;
}

}  // namespace viwid::csi::testing
