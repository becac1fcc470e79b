// The sign of the spatial phase term and the antenna order, checked against
// geometry: a point source at a known position, each antenna's path length
// from coordinates, the channel synthesized from those delays alone
// (exp(-j 2 pi f_n d_m / c), no steering formula), and the source's azimuth
// back from the frontend.
#include <cmath>

#include <gtest/gtest.h>

#include "test_util.h"
#include "viwid/csi/subcarriers.h"

namespace viwid::csi {
namespace {

using testing::AbsDiffDeg;
using testing::Deg;
using testing::OnDemand;
using testing::Rad;

// One packet from a point source at `source` (array frame, metres).
CsiPacket FromPointSource(const ArrayGeometry& array, const Eigen::Vector2d& source,
                          bool conjugate = false, std::vector<int> order = {}) {
  CsiPacket p;
  p.transmitter = "src";
  p.channel = 42;
  p.bandwidth = Bandwidth::k80MHz;
  p.num_rx = array.num_antennas();
  p.num_tx = 1;
  p.subcarriers = DataSubcarriers(Bandwidth::k80MHz);
  p.rssi_dbm = -40;
  p.t_ns = 1000;
  const double fc = *ChannelCenterFrequencyHz(42);
  for (int k : p.subcarriers) {
    const double f = fc + k * kSubcarrierSpacingHz;
    for (int m = 0; m < array.num_antennas(); ++m) {
      const int antenna = order.empty() ? m : order[static_cast<size_t>(m)];
      const double d = (source - array.positions()[static_cast<size_t>(antenna)]).norm();
      std::complex<double> x = std::polar(1.0 / d, -2.0 * kPi * f * d / kSpeedOfLight);
      if (conjugate) x = std::conj(x);
      p.h.emplace_back(x);
    }
  }
  return p;
}

double AzimuthOf(const CsiPacket& p, const ArrayGeometry& array) {
  Frontend f(OnDemand(), array);
  EXPECT_EQ(f.AddPacket(p).result, PacketResult::kAccepted);
  const auto b = f.EstimateNow(p.transmitter);
  EXPECT_TRUE(b);
  return b ? b->azimuth_rad : NAN;
}

TEST(Convention, SquareArrayAllAroundTheCircle) {
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  for (int deg = -180; deg < 180; deg += 10) {
    const double az = Rad(deg + 3.0);  // off the grid
    const Eigen::Vector2d source = 4.0 * Eigen::Vector2d(std::cos(az), std::sin(az));
    EXPECT_LT(AbsDiffDeg(AzimuthOf(FromPointSource(array, source), array), az), 0.2) << deg;
  }
}

TEST(Convention, LinearArrayFacesPlusXAndMirrorsTheBack) {
  const ArrayGeometry array = *ArrayGeometry::UniformLinearHalfWavelength(4, 42);
  for (int deg = -80; deg <= 80; deg += 10) {
    const double az = Rad(deg + 1.5);
    const Eigen::Vector2d front = 6.0 * Eigen::Vector2d(std::cos(az), std::sin(az));
    EXPECT_LT(AbsDiffDeg(AzimuthOf(FromPointSource(array, front), array), az), 0.2) << deg;
    // The same direction from behind (x < 0) reads as its mirror image.
    const double back = kPi - az;
    const Eigen::Vector2d behind = 6.0 * Eigen::Vector2d(std::cos(back), std::sin(back));
    EXPECT_LT(AbsDiffDeg(AzimuthOf(FromPointSource(array, behind), array), az), 0.2) << deg;
  }
}

TEST(Convention, TheWrongSignPointsTheOtherWay) {
  // With exp(-j 2 pi f tau) the conjugated channel (the paper's sign) is the
  // wave from the opposite direction: a wrong sign would be caught here.
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  const double az = Rad(40.0);
  const Eigen::Vector2d source = 4.0 * Eigen::Vector2d(std::cos(az), std::sin(az));
  const double got = AzimuthOf(FromPointSource(array, source, /*conjugate=*/true), array);
  EXPECT_LT(AbsDiffDeg(got, az + kPi), 0.5) << Deg(got);
}

TEST(Convention, TheAntennaOrderMatters) {
  // Antennas 1 and 3 swapped: the bearing moves, so the order is pinned.
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  const double az = Rad(20.0);
  const Eigen::Vector2d source = 4.0 * Eigen::Vector2d(std::cos(az), std::sin(az));
  const double got = AzimuthOf(FromPointSource(array, source, false, {0, 3, 2, 1}), array);
  EXPECT_GT(AbsDiffDeg(got, az), 20.0) << Deg(got);
}

TEST(Convention, GeometricSimulatorAgrees) {
  // The channel simulator's geometric mode (exact per-antenna distances) with
  // a rotated and shifted array pose: the bearing is the source's direction
  // in the array frame.
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  sim::RadioConfig radio;
  sim::Impairments imp;
  imp.random_common_phase = false;
  imp.max_sto_s = 0.0;
  const sim::ChannelSimulator simulator(radio, imp);
  std::mt19937_64 rng(3);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() << 2.0, -1.0, 0.3;
  pose.linear() = Eigen::AngleAxisd(Rad(70.0), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int i = 0; i < 12; ++i) {
    const double a = Rad(30.0 * i + 7.0);
    const Eigen::Vector3d source(2.0 + 5.0 * std::cos(a), -1.0 + 5.0 * std::sin(a), 0.3);
    const sim::PathSet paths = sim::GeometricPaths(array, pose, source, sim::Scene{}, 5210e6);
    const CsiPacket p = simulator.Packet(array, paths, 400.0, 1000, rng);
    const double truth = sim::TrueAzimuth(pose, source);
    EXPECT_NEAR(Deg(WrapAngle(truth - (a - Rad(70.0)))), 0.0, 1e-9);
    EXPECT_LT(AbsDiffDeg(AzimuthOf(p, array), truth), 0.2) << i;
  }
}

}  // namespace
}  // namespace viwid::csi
