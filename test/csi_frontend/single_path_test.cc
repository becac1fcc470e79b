// Noise-free single plane-wave path (per-subcarrier wavelength in the
// simulator, centre wavelength in the estimator): the bearing comes back.
#include <gtest/gtest.h>

#include "test_util.h"

namespace viwid::csi {
namespace {

using testing::AbsDiffDeg;
using testing::BearingOf;
using testing::OnDemand;
using testing::Rad;
using testing::SinglePath;

double WorstError(const ArrayGeometry& array, Algorithm algorithm, Bandwidth bw, int channel,
                  int from_deg, int to_deg, int step_deg) {
  sim::RadioConfig radio;
  radio.bandwidth = bw;
  radio.channel = channel;
  const sim::ChannelSimulator simulator(radio, sim::Impairments{});
  std::mt19937_64 rng(11);
  double worst = 0.0;
  for (int deg = from_deg; deg <= to_deg; deg += step_deg) {
    const double az = Rad(deg + 0.37);
    std::vector<CsiPacket> packets;
    for (int i = 0; i < 3; ++i) {
      packets.push_back(simulator.Packet(array, SinglePath(az), 1000.0, 1000 + i * 10'000'000, rng));
    }
    const auto b = BearingOf(packets, array, OnDemand(algorithm));
    EXPECT_TRUE(b) << deg;
    if (b) worst = std::max(worst, AbsDiffDeg(b->azimuth_rad, az));
  }
  return worst;
}

TEST(SinglePath, SquareArray36AnglesWithin0p2Degrees) {
  const ArrayGeometry square = ArrayGeometry::Square19mm();
  const double worst = WorstError(square, Algorithm::kPcab, Bandwidth::k80MHz, 42, -180, 170, 10);
  EXPECT_LT(worst, 0.2);
  // Measured: the centre wavelength costs nothing measurable on 80 MHz.
  EXPECT_LT(worst, 0.01);
  RecordProperty("worst_error_deg", std::to_string(worst));
}

TEST(SinglePath, LinearArrayMinus80To80Within0p2Degrees) {
  const ArrayGeometry linear = *ArrayGeometry::UniformLinearHalfWavelength(4, 42);
  const double worst = WorstError(linear, Algorithm::kPcab, Bandwidth::k80MHz, 42, -80, 80, 5);
  EXPECT_LT(worst, 0.2);
  RecordProperty("worst_error_deg", std::to_string(worst));
}

TEST(SinglePath, OtherBandwidthsAndBands) {
  const ArrayGeometry square = ArrayGeometry::Square19mm();
  EXPECT_LT(WorstError(square, Algorithm::kPcab, Bandwidth::k20MHz, 36, -180, 170, 30), 0.2);
  EXPECT_LT(WorstError(square, Algorithm::kPcab, Bandwidth::k40MHz, 38, -180, 170, 30), 0.2);
  EXPECT_LT(WorstError(square, Algorithm::kPcab, Bandwidth::k20MHz, 6, -180, 170, 30), 0.2);
}

TEST(SinglePath, BaselinesAgreeOnASinglePath) {
  const ArrayGeometry square = ArrayGeometry::Square19mm();
  EXPECT_LT(WorstError(square, Algorithm::kFft2d, Bandwidth::k80MHz, 42, -180, 170, 20), 0.2);
  EXPECT_LT(WorstError(square, Algorithm::kMusic, Bandwidth::k80MHz, 42, -180, 170, 20), 0.2);
  const ArrayGeometry linear = *ArrayGeometry::UniformLinearHalfWavelength(4, 42);
  EXPECT_LT(WorstError(linear, Algorithm::kFft2d, Bandwidth::k20MHz, 36, -80, 80, 20), 0.2);
}

}  // namespace
}  // namespace viwid::csi
