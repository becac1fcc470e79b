// PCAB's covariance is blind to anything shared by all antennas: a random
// common phase and a linear phase slope across subcarriers (STO) per packet
// change no bearing; neither does scaling the amplitude.
#include <gtest/gtest.h>

#include "test_util.h"

namespace viwid::csi {
namespace {

using testing::AbsDiffDeg;
using testing::BearingOf;
using testing::Rad;

std::vector<CsiPacket> Window(const ArrayGeometry& array, const sim::PathSet& paths,
                              bool impaired, uint64_t seed) {
  sim::Impairments imp;
  imp.random_common_phase = impaired;
  imp.max_sto_s = impaired ? 200e-9 : 0.0;
  const sim::ChannelSimulator simulator(sim::RadioConfig{}, imp);
  std::mt19937_64 rng(seed);
  std::vector<CsiPacket> w;
  for (int i = 0; i < 20; ++i) {
    const sim::PathSet moved = sim::TranslatePaths(paths, Eigen::Vector3d(0.003 * i, 0.001 * i, 0));
    w.push_back(simulator.Packet(array, moved, 1000.0, 1000 + i * 10'000'000LL, rng));
  }
  return w;
}

TEST(Invariance, CommonPhaseAndStoSlopeChangeNothing) {
  std::mt19937_64 rng(5);
  for (const bool linear : {false, true}) {
    const ArrayGeometry array =
        linear ? *ArrayGeometry::UniformLinearHalfWavelength(4, 42) : ArrayGeometry::Square19mm();
    for (int trial = 0; trial < 10; ++trial) {
      const double az = Rad(linear ? -70.0 + 15.0 * trial : -170.0 + 35.0 * trial);
      const sim::PathSet paths = sim::RandomMultipath(az, sim::MultipathOptions{}, rng);
      const auto clean = BearingOf(Window(array, paths, false, 1), array);
      const auto impaired = BearingOf(Window(array, paths, true, 2), array);
      ASSERT_TRUE(clean && impaired);
      EXPECT_LT(AbsDiffDeg(clean->azimuth_rad, impaired->azimuth_rad), 0.01) << trial;
      EXPECT_NEAR(clean->quality, impaired->quality, 1e-4);
    }
  }
}

TEST(Invariance, AmplitudeScalingChangesNothing) {
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  std::mt19937_64 rng(8);
  const sim::PathSet paths = sim::RandomMultipath(Rad(123.0), sim::MultipathOptions{}, rng);
  const std::vector<CsiPacket> w = Window(array, paths, true, 3);
  const auto reference = BearingOf(w, array);
  ASSERT_TRUE(reference);
  for (const float scale : {1e-4f, 0.5f, 3.0f, 1e4f}) {
    std::vector<CsiPacket> scaled = w;
    for (CsiPacket& p : scaled) {
      for (auto& v : p.h) v *= scale;
    }
    const auto b = BearingOf(scaled, array);
    ASSERT_TRUE(b);
    EXPECT_LT(AbsDiffDeg(b->azimuth_rad, reference->azimuth_rad), 1e-6) << scale;
    EXPECT_NEAR(b->quality, reference->quality, 1e-6);
  }
}

}  // namespace
}  // namespace viwid::csi
