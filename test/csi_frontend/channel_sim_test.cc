#include "viwid/sim/channel_sim.h"

#include <cmath>

#include <gtest/gtest.h>

#include "viwid/csi/subcarriers.h"

namespace viwid::sim {
namespace {

using csi::kPi;
using csi::kSpeedOfLight;

Path OnePath(double az, double delay) {
  Path p;
  p.azimuth_rad = az;
  p.delay_s = delay;
  p.gain = 0.01;
  p.direct = true;
  return p;
}

TEST(ChannelSim, NoiseFreePlaneWaveMatchesGeometry) {
  const csi::ArrayGeometry array = csi::ArrayGeometry::Square19mm();
  Impairments imp;
  imp.random_common_phase = false;
  imp.max_sto_s = 0.0;
  const ChannelSimulator sim(RadioConfig{}, imp);
  PathSet set;
  set.paths.push_back(OnePath(0.4, 25e-9));
  std::mt19937_64 rng(1);
  const csi::CsiPacket p = sim.Packet(array, set, 1000.0, 7, rng);
  ASSERT_EQ(p.num_rx, 4);
  ASSERT_EQ(p.h.size(), 234u * 4u);
  EXPECT_EQ(p.t_ns, 7);
  EXPECT_EQ(p.subcarriers, csi::DataSubcarriers(csi::Bandwidth::k80MHz));
  // Antenna m at subcarrier n: exp(-j 2 pi f_n (tau - (r_m . u) / c)).
  for (size_t n : {0u, 100u, 233u}) {
    const double f = 5210e6 + p.subcarriers[n] * csi::kSubcarrierSpacingHz;
    for (int m = 0; m < 4; ++m) {
      const Eigen::Vector2d u(std::cos(0.4), std::sin(0.4));
      const double tau = 25e-9 - array.positions()[m].dot(u) / kSpeedOfLight;
      const std::complex<double> expected = 0.01 * std::polar(1.0, -2 * kPi * f * tau);
      EXPECT_NEAR(std::abs(std::complex<double>(p.h[n * 4 + m]) - expected), 0.0, 1e-7);
    }
  }
  EXPECT_NEAR(p.rssi_dbm, -40.0, 1e-9);  // |0.01|^2 mW
}

TEST(ChannelSim, SnrSetsTheNoisePower) {
  const csi::ArrayGeometry array = csi::ArrayGeometry::Square19mm();
  const ChannelSimulator sim(RadioConfig{}, Impairments{});
  PathSet set;
  set.paths.push_back(OnePath(1.0, 10e-9));
  for (const double snr : {5.0, 20.0}) {
    double noise = 0.0, signal = 0.0;
    for (int i = 0; i < 20; ++i) {
      std::mt19937_64 a(i), b(i);
      const csi::CsiPacket clean = sim.Packet(array, set, 1000.0, 1, a);
      const csi::CsiPacket noisy = sim.Packet(array, set, snr, 1, b);
      for (size_t k = 0; k < clean.h.size(); ++k) {
        signal += std::norm(clean.h[k]);
        noise += std::norm(noisy.h[k] - clean.h[k]);
      }
    }
    EXPECT_NEAR(10 * std::log10(signal / noise), snr, 0.2);
  }
}

TEST(ChannelSim, SeededAndDeterministic) {
  const csi::ArrayGeometry array = csi::ArrayGeometry::Square19mm();
  const ChannelSimulator sim(RadioConfig{}, Impairments{});
  std::mt19937_64 a(9), b(9), c(10);
  const PathSet pa = RandomMultipath(0.3, MultipathOptions{}, a);
  const PathSet pb = RandomMultipath(0.3, MultipathOptions{}, b);
  const PathSet pc = RandomMultipath(0.3, MultipathOptions{}, c);
  EXPECT_EQ(sim.Packet(array, pa, 20, 1, a).h, sim.Packet(array, pb, 20, 1, b).h);
  EXPECT_NE(sim.Packet(array, pa, 20, 1, a).h, sim.Packet(array, pc, 20, 1, c).h);
}

TEST(ChannelSim, RandomMultipathShape) {
  std::mt19937_64 rng(2);
  MultipathOptions o;
  for (int i = 0; i < 50; ++i) {
    const PathSet s = RandomMultipath(1.0, o, rng);
    ASSERT_GE(s.paths.size(), 4u);
    ASSERT_LE(s.paths.size(), 7u);
    EXPECT_EQ(s.DirectIndex(), 0);
    const double a0 = std::abs(s.paths[0].gain);
    for (size_t k = 1; k < s.paths.size(); ++k) {
      EXPECT_GE(std::abs(csi::WrapAngle(s.paths[k].azimuth_rad - 1.0)), o.min_separation_rad - 1e-12);
      EXPECT_GE(s.paths[k].delay_s - s.paths[0].delay_s, o.min_excess_delay_s - 1e-15);
      EXPECT_LE(std::abs(s.paths[k].gain), o.max_rel_amplitude * a0 + 1e-15);
    }
  }
  o.nlos = true;
  o.nlos_direct_factor = 0.1;
  const PathSet nlos = RandomMultipath(1.0, o, rng);
  EXPECT_NEAR(std::abs(nlos.paths[0].gain), 0.1 * std::sqrt(1e-5), 1e-12);
}

TEST(ChannelSim, TranslateShortensPathsTowardsTheSource) {
  PathSet s;
  s.paths.push_back(OnePath(0.0, 10e-9));
  s.paths.push_back(OnePath(kPi / 2, 20e-9));
  const PathSet t = TranslatePaths(s, Eigen::Vector3d(0.3, 0, 0));
  EXPECT_NEAR(t.paths[0].delay_s, 10e-9 - 0.3 / kSpeedOfLight, 1e-18);
  EXPECT_NEAR(t.paths[1].delay_s, 20e-9, 1e-18);
}

TEST(ChannelSim, NexmonFlipNegatesTheLowestSubband) {
  const csi::ArrayGeometry array = csi::ArrayGeometry::Square19mm();
  Impairments a, b;
  a.random_common_phase = b.random_common_phase = false;
  a.max_sto_s = b.max_sto_s = 0.0;
  b.nexmon_subband_flip = true;
  PathSet set;
  set.paths.push_back(OnePath(0.2, 5e-9));
  std::mt19937_64 r1(1), r2(1);
  const csi::CsiPacket pa = ChannelSimulator(RadioConfig{}, a).Packet(array, set, 1000.0, 1, r1);
  const csi::CsiPacket pb = ChannelSimulator(RadioConfig{}, b).Packet(array, set, 1000.0, 1, r2);
  for (size_t n = 0; n < pa.subcarriers.size(); ++n) {
    const float sign = pa.subcarriers[n] < -64 ? -1.0f : 1.0f;
    EXPECT_NEAR(std::abs(pb.h[n * 4] - sign * pa.h[n * 4]), 0.0f, 1e-9f) << pa.subcarriers[n];
  }
}

TEST(ChannelSim, GeometricImageSources) {
  const csi::ArrayGeometry array = csi::ArrayGeometry::Square19mm();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() << 2.0, 3.0, 0.4;
  const Eigen::Vector3d source(6.0, 4.0, 2.5);
  Scene scene;
  scene.reflectors = BoxRoom(0, 0, 10, 8, 0, 3);
  const PathSet paths = GeometricPaths(array, pose, source, scene, 5210e6);
  ASSERT_EQ(paths.paths.size(), 7u);  // direct + 6 first-order
  const Path& direct = paths.paths[0];
  EXPECT_TRUE(direct.direct);
  EXPECT_NEAR(direct.azimuth_rad, std::atan2(1.0, 4.0), 1e-12);
  EXPECT_NEAR(direct.delay_s * kSpeedOfLight, (source - pose.translation()).norm(), 1e-9);
  ASSERT_EQ(direct.antenna_delay_s.size(), 4u);
  const Eigen::Vector3d a0 = pose * Eigen::Vector3d(0.0095, 0.0095, 0);
  EXPECT_NEAR(direct.antenna_delay_s[0] * kSpeedOfLight, (source - a0).norm(), 1e-9);
  // Free-space amplitude at 20 dBm: sqrt(100 mW) * lambda / (4 pi d).
  const double lambda = kSpeedOfLight / 5210e6;
  EXPECT_NEAR(std::abs(direct.gain), 10.0 * lambda / (4 * kPi * (source - pose.translation()).norm()), 1e-12);
  // The wall x = 10 mirrors the source to x = 14.
  bool found = false;
  for (const Path& p : paths.paths) {
    const double d = (Eigen::Vector3d(14.0, 4.0, 2.5) - pose.translation()).norm();
    if (std::abs(p.delay_s * kSpeedOfLight - d) < 1e-9) {
      found = true;
      EXPECT_NEAR(std::abs(p.gain), 0.5 * 10.0 * lambda / (4 * kPi * d), 1e-12);
      EXPECT_LT(std::real(p.gain), 0.0);  // reflection flips the sign
    }
  }
  EXPECT_TRUE(found);
  scene.second_order = true;
  EXPECT_GT(GeometricPaths(array, pose, source, scene, 5210e6).paths.size(), 7u);
}

TEST(ChannelSim, ObstacleAttenuatesTheDirectPath) {
  const csi::ArrayGeometry array = csi::ArrayGeometry::Square19mm();
  const Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d source(5.0, 0.0, 0.0);
  Scene scene;
  const double open = std::abs(GeometricPaths(array, pose, source, scene, 5210e6).paths[0].gain);
  scene.obstacles.push_back({Eigen::Vector2d(2.5, -1.0), Eigen::Vector2d(2.5, 1.0), 0.1});
  const PathSet blocked = GeometricPaths(array, pose, source, scene, 5210e6);
  EXPECT_NEAR(std::abs(blocked.paths[0].gain), 0.1 * open, 1e-12);
  EXPECT_TRUE(blocked.paths[0].direct);
}

TEST(ChannelSim, RejectsBadConfiguration) {
  RadioConfig r;
  r.channel = 999;
  EXPECT_THROW(ChannelSimulator(r, Impairments{}), std::invalid_argument);
}

}  // namespace
}  // namespace viwid::sim
