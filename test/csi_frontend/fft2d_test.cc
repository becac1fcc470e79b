// The 2D-FFT baseline: delay separation, the earliest-strong peak rule and
// the nexmon 80 MHz sub-band sign fix (which PCAB does not need).
#include "viwid/csi/fft2d.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace viwid::csi {
namespace {

using testing::AbsDiffDeg;
using testing::BearingOf;
using testing::OnDemand;
using testing::Rad;

// A direct path and a STRONGER reflection `excess` later from elsewhere.
sim::PathSet StrongLateReflection(double direct_az, double reflection_az, double excess = 40e-9) {
  sim::PathSet s = testing::SinglePath(direct_az, 20e-9);
  sim::Path r;
  r.azimuth_rad = reflection_az;
  r.delay_s = 20e-9 + excess;
  r.gain = std::polar(1.5e-3, 1.0);
  s.paths.push_back(r);
  return s;
}

TEST(Fft2d, EarliestStrongPeakFindsTheDirectPath) {
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  const sim::ChannelSimulator simulator(sim::RadioConfig{}, sim::Impairments{});
  std::mt19937_64 rng(3);
  const double direct = Rad(30.0), reflection = Rad(-100.0);
  const std::vector<CsiPacket> w = {
      simulator.Packet(array, StrongLateReflection(direct, reflection), 40.0, 1000, rng)};
  FrontendOptions o = OnDemand(Algorithm::kFft2d);
  o.estimator.fft2d_peak = Fft2dPeak::kStrongest;
  const auto strongest = BearingOf(w, array, o);
  o.estimator.fft2d_peak = Fft2dPeak::kEarliestStrong;
  o.estimator.fft2d_earliest_threshold_db = 6.0;  // the direct path is 3.5 dB weaker
  const auto earliest = BearingOf(w, array, o);
  ASSERT_TRUE(strongest && earliest);
  EXPECT_LT(AbsDiffDeg(strongest->azimuth_rad, reflection), 3.0);
  EXPECT_LT(AbsDiffDeg(earliest->azimuth_rad, direct), 3.0);
}

TEST(Fft2d, NexmonSubbandFixRestoresTheDelayDomain) {
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  sim::Impairments nexmon;
  nexmon.nexmon_subband_flip = true;
  const sim::ChannelSimulator flipped(sim::RadioConfig{}, nexmon);
  const sim::ChannelSimulator clean(sim::RadioConfig{}, sim::Impairments{});
  std::mt19937_64 rng(4);
  const sim::PathSet paths = StrongLateReflection(Rad(30.0), Rad(-100.0));
  std::vector<CsiPacket> raw, reference;
  for (int i = 0; i < 5; ++i) {
    std::mt19937_64 a(i), b(i);
    // Noise-free: the simulator adds noise after the flip.
    raw.push_back(flipped.Packet(array, paths, 1000.0, 1000 + i * 1'000'000LL, a));
    reference.push_back(clean.Packet(array, paths, 1000.0, 1000 + i * 1'000'000LL, b));
  }
  FrontendOptions o = OnDemand(Algorithm::kFft2d);
  o.estimator.fft2d_peak = Fft2dPeak::kEarliestStrong;
  o.estimator.fft2d_earliest_threshold_db = 6.0;
  const auto truth = BearingOf(reference, array, o);
  o.nexmon_subband_fix = true;
  const auto fixed = BearingOf(raw, array, o);
  ASSERT_TRUE(truth && fixed);
  EXPECT_LT(AbsDiffDeg(fixed->azimuth_rad, truth->azimuth_rad), 1e-3);
  // PCAB's covariance is blind to the flip (shared by all antennas).
  const auto pcab_raw = BearingOf(raw, array);
  const auto pcab_ref = BearingOf(reference, array);
  ASSERT_TRUE(pcab_raw && pcab_ref);
  EXPECT_LT(AbsDiffDeg(pcab_raw->azimuth_rad, pcab_ref->azimuth_rad), 1e-3);
  // Unfixed, the flipped sub-band smears the delay profile: the direct
  // path's bin also holds a quarter-band (50 ns wide) copy of the
  // reflection, which moves the bearing (measured 0.53 deg here).
  o.nexmon_subband_fix = false;
  const auto broken = BearingOf(raw, array, o);
  ASSERT_TRUE(broken);
  EXPECT_GT(AbsDiffDeg(broken->azimuth_rad, truth->azimuth_rad), 0.2);
  RecordProperty("unfixed_error_deg", std::to_string(AbsDiffDeg(broken->azimuth_rad, truth->azimuth_rad)));
}

TEST(Fft2d, FullFftBinsAndNoDelayLimit) {
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  sim::RadioConfig radio;
  radio.full_fft = true;
  radio.fill_subcarrier_list = false;  // 256 values: the full-FFT table by size
  const sim::ChannelSimulator simulator(radio, sim::Impairments{});
  std::mt19937_64 rng(5);
  FrontendOptions o = OnDemand(Algorithm::kFft2d);
  o.estimator.fft2d_max_delay_s = 0.0;
  o.estimator.fft2d_delay_oversample = 2;
  const auto b = BearingOf({simulator.Packet(array, testing::SinglePath(Rad(-140.0)), 30.0, 1, rng)}, array, o);
  ASSERT_TRUE(b);
  EXPECT_LT(AbsDiffDeg(b->azimuth_rad, Rad(-140.0)), 1.0);
}

}  // namespace
}  // namespace viwid::csi
