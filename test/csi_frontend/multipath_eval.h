// Shared by the multipath test and the accuracy bench tool: one simulated
// set of windows (direct path + 3..6 reflections, the array moving a little
// between packets, random common phase / STO per packet, noise), fed to
// each algorithm through the Frontend, giving absolute bearing errors.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "viwid/csi/frontend.h"
#include "viwid/sim/channel_sim.h"

namespace viwid::csi::eval {

struct Trial {
  double true_azimuth_rad = 0.0;   // at the window centre (the bearing's time)
  std::vector<CsiPacket> packets;  // one window, time-ordered
  std::vector<double> packet_truth;  // true azimuth at each packet
};

struct SetConfig {
  int trials = 100;
  int packets_per_window = 50;      // 0.5 s at 100 packets/s
  double packet_rate_hz = 100.0;
  double speed_mps = 0.3;           // array motion within the window
  double snr_db = 20.0;
  int channel = 42;
  Bandwidth bandwidth = Bandwidth::k80MHz;
  bool linear = false;              // 4-antenna lambda/2 linear array instead of the square
  // Geometric instead of statistical multipath: a 12 m x 9 m x 3 m room
  // (walls |r| = 0.4, floor/ceiling 0.3, first-order image sources), the AP
  // at 2.8 m, the array at 0.3 m with a random yaw, >= 2 m apart.
  bool room = false;
  sim::MultipathOptions multipath;
  uint64_t seed = 1;
};

inline ArrayGeometry SetArray(const SetConfig& c) {
  return c.linear ? *ArrayGeometry::UniformLinearHalfWavelength(4, c.channel)
                  : ArrayGeometry::Square19mm();
}

inline std::vector<Trial> MakeSet(const SetConfig& c) {
  std::mt19937_64 rng(c.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const ArrayGeometry array = SetArray(c);
  sim::RadioConfig radio;
  radio.channel = c.channel;
  radio.bandwidth = c.bandwidth;
  sim::Impairments imp;  // random common phase + STO, calibrated hardware
  const sim::ChannelSimulator simulator(radio, imp);
  std::vector<Trial> set;
  sim::Scene scene;
  scene.reflectors = sim::BoxRoom(0.0, 0.0, 12.0, 9.0, 0.0, 3.0, 0.4, 0.3);
  for (int t = 0; t < c.trials && c.room; ++t) {
    Trial trial;
    const Eigen::Vector3d ap(0.5 + 11.0 * uni(rng), 0.5 + 8.0 * uni(rng), 2.8);
    Eigen::Vector3d start;
    do {
      start = Eigen::Vector3d(0.5 + 11.0 * uni(rng), 0.5 + 8.0 * uni(rng), 0.3);
    } while ((start - ap).head<2>().norm() < 2.0);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(2.0 * kPi * uni(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const double heading = 2.0 * kPi * uni(rng);
    const Eigen::Vector3d step = (c.speed_mps / c.packet_rate_hz) *
                                 Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);
    for (int i = 0; i < c.packets_per_window; ++i) {
      pose.translation() = start + static_cast<double>(i) * step;
      trial.packet_truth.push_back(sim::TrueAzimuth(pose, ap));
      if (i == c.packets_per_window / 2) trial.true_azimuth_rad = trial.packet_truth.back();
      const sim::PathSet paths = sim::GeometricPaths(array, pose, ap, scene, simulator.center_frequency_hz());
      const auto t_ns = static_cast<int64_t>(std::llround(1e9 * (1.0 + t * 10.0 + i / c.packet_rate_hz)));
      trial.packets.push_back(simulator.Packet(array, paths, c.snr_db, t_ns, rng));
    }
    set.push_back(std::move(trial));
  }
  for (int t = 0; t < c.trials && !c.room; ++t) {
    Trial trial;
    trial.true_azimuth_rad = c.linear ? (-80.0 + 160.0 * uni(rng)) * kPi / 180.0
                                      : WrapAngle(2.0 * kPi * uni(rng));
    const sim::PathSet paths = sim::RandomMultipath(trial.true_azimuth_rad, c.multipath, rng);
    const double heading = 2.0 * kPi * uni(rng);
    const Eigen::Vector3d step = (c.speed_mps / c.packet_rate_hz) *
                                 Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);
    for (int i = 0; i < c.packets_per_window; ++i) {
      const sim::PathSet moved = sim::TranslatePaths(paths, static_cast<double>(i) * step);
      const auto t_ns = static_cast<int64_t>(std::llround(1e9 * (1.0 + t * 10.0 + i / c.packet_rate_hz)));
      trial.packets.push_back(simulator.Packet(array, moved, c.snr_db, t_ns, rng));
      trial.packet_truth.push_back(trial.true_azimuth_rad);
    }
    set.push_back(std::move(trial));
  }
  return set;
}

// Absolute errors (degrees). window_packets > 1: one bearing per trial from
// the last window_packets packets of its window. window_packets == 1: one
// bearing per packet (per-packet estimators, P2SLAM style), all of them.
inline std::vector<double> Errors(const SetConfig& c, const std::vector<Trial>& set,
                                  Algorithm algorithm, int window_packets,
                                  Fft2dPeak peak = Fft2dPeak::kStrongest,
                                  double music_threshold = 0.5) {
  FrontendOptions o;
  o.algorithm = algorithm;
  o.min_window_packets = 1;
  o.max_window_packets = window_packets;
  o.window_s = 10.0;
  o.min_rssi_dbm = -200.0;
  o.emit_rate_hz = window_packets == 1 ? 0.0 : 1e-3;  // every packet, or on request
  o.estimator.fft2d_peak = peak;
  o.estimator.music_signal_threshold = music_threshold;
  std::vector<double> errors;
  auto record = [&](const std::optional<Bearing>& b, double truth) {
    errors.push_back(b ? std::abs(WrapAngle(b->azimuth_rad - truth)) * 180.0 / kPi : 180.0);
  };
  for (const Trial& trial : set) {
    Frontend f(o, SetArray(c));
    for (size_t i = 0; i < trial.packets.size(); ++i) {
      const AddResult r = f.AddPacket(trial.packets[i]);
      if (window_packets == 1) record(r.bearing, trial.packet_truth[i]);
    }
    if (window_packets != 1) record(f.EstimateNow(trial.packets.front().transmitter), trial.true_azimuth_rad);
  }
  return errors;
}

inline double Percentile(const std::vector<double>& values, double q) {
  if (values.empty()) return 0.0;
  std::vector<double> v(values);
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace viwid::csi::eval
