#include "viwid/csi/calibration.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include <gtest/gtest.h>

#include "test_util.h"
#include "viwid/csi/calibration_estimate.h"
#include "viwid/csi/subcarriers.h"

namespace viwid::csi {
namespace {

using testing::AbsDiffDeg;
using testing::BearingOf;
using testing::Deg;
using testing::Rad;

CalibrationLoad Parse(const std::string& text) {
  std::istringstream in(text);
  return ParseCalibration(in, "cal.txt");
}

TEST(CalibrationFile, PerAntennaRoundTrip) {
  const Calibration c = Calibration::PerAntenna({{1, 0}, {0.5, -0.5}, {0, 1}, {-0.25, 0.125}});
  const CalibrationLoad back = Parse(FormatCalibration(c));
  ASSERT_TRUE(back.calibration) << back.error;
  EXPECT_FALSE(back.calibration->per_subcarrier());
  EXPECT_TRUE(back.calibration->gains().isApprox(c.gains(), 1e-15));
}

TEST(CalibrationFile, PerSubcarrierRoundTripAndNearestColumn) {
  Eigen::MatrixXcd g(2, 3);
  g << 1.0, 2.0, 3.0, std::complex<double>(0, 1), 1.5, -1.0;
  const auto c = Calibration::PerSubcarrier({-10, 0, 10}, g);
  ASSERT_TRUE(c);
  const CalibrationLoad back = Parse(FormatCalibration(*c));
  ASSERT_TRUE(back.calibration) << back.error;
  EXPECT_TRUE(back.calibration->per_subcarrier());
  EXPECT_EQ(back.calibration->subcarriers(), (std::vector<int>{-10, 0, 10}));
  EXPECT_TRUE(back.calibration->gains().isApprox(g, 1e-15));
  EXPECT_EQ(c->ColumnFor(-100), 0);
  EXPECT_EQ(c->ColumnFor(-6), 0);
  EXPECT_EQ(c->ColumnFor(-4), 1);
  EXPECT_EQ(c->ColumnFor(10), 2);
  EXPECT_EQ(c->ColumnFor(99), 2);
  EXPECT_EQ(c->Gain(1, 0), std::complex<double>(1.5, 0));
}

TEST(CalibrationFile, CommentsAndBlankLines) {
  const CalibrationLoad c = Parse(
      "# made by hand\n\nviwid-csi-calibration 1  # version\nantennas 2\nmode per_antenna\n"
      "1 0 1\n0 1 0   # antenna 0\n");
  ASSERT_TRUE(c.calibration) << c.error;
  EXPECT_EQ(c.calibration->Gain(1, 5), std::complex<double>(0, 1));
}

TEST(CalibrationFile, ErrorsNameTheLine) {
  struct Case {
    const char* text;
    const char* expected;  // substring of the error
  };
  const Case cases[] = {
      {"hello\n", "cal.txt:1: expected 'viwid-csi-calibration 1'"},
      {"viwid-csi-calibration 2\n", "cal.txt:1: unsupported version 2"},
      {"viwid-csi-calibration 1\nantennas 0\n", "cal.txt:2: antennas must be 1..16"},
      {"viwid-csi-calibration 1\nantennas 2\nmode fancy\n", "cal.txt:3: mode must be"},
      {"viwid-csi-calibration 1\nantennas 2\nmode per_antenna\n0 1 0\n0 1 0\n", "cal.txt:5: duplicate antenna 0"},
      {"viwid-csi-calibration 1\nantennas 2\nmode per_antenna\n2 1 0\n", "cal.txt:4: antenna index out of range"},
      {"viwid-csi-calibration 1\nantennas 2\nmode per_antenna\n0 nan 0\n", "cal.txt:4:"},
      {"viwid-csi-calibration 1\nantennas 2\nmode per_antenna\n0 0 0\n", "cal.txt:4: gain not finite"},
      {"viwid-csi-calibration 1\nantennas 2\nmode per_antenna\n0 1 0 7\n", "cal.txt:4: expected '<antenna> <re> <im>'"},
      {"viwid-csi-calibration 1\nantennas 2\nmode per_antenna\n0 1 0\n", "expected 2 antenna lines, got 1"},
      {"viwid-csi-calibration 1\nantennas 2\n", "incomplete header"},
      {"viwid-csi-calibration 1\nantennas 2\nmode per_subcarrier\n0 5 1 0\n1 6 1 0\n", "subcarrier 5 has 1 of 2 antennas"},
  };
  for (const Case& c : cases) {
    const CalibrationLoad r = Parse(c.text);
    EXPECT_FALSE(r.calibration) << c.text;
    EXPECT_NE(r.error.find(c.expected), std::string::npos) << r.error << " / wanted " << c.expected;
  }
}

TEST(CalibrationFile, SaveAndLoad) {
  const std::string path = ::testing::TempDir() + "/viwid_cal_test.txt";
  const Calibration c = Calibration::PerAntenna({{1, 0}, {0, -1}, {0.7, 0.7}, {1, 1}});
  std::string error;
  ASSERT_TRUE(SaveCalibration(c, path, &error)) << error;
  const CalibrationLoad back = LoadCalibration(path);
  ASSERT_TRUE(back.calibration) << back.error;
  EXPECT_TRUE(back.calibration->gains().isApprox(c.gains(), 1e-15));
  std::remove(path.c_str());
  const CalibrationLoad missing = LoadCalibration(path);
  EXPECT_FALSE(missing.calibration);
  EXPECT_NE(missing.error.find("cannot open"), std::string::npos);
}

// Packets of a static receiver beside a transmitter at a known bearing,
// with light multipath and noise, through hardware with `gains`.
std::vector<CalibrationSample> Recording(const ArrayGeometry& array,
                                         const std::vector<std::complex<double>>& gains,
                                         std::mt19937_64& rng, double snr_db = 25.0) {
  sim::Impairments imp;
  imp.antenna_gain = gains;
  const sim::ChannelSimulator simulator(sim::RadioConfig{}, imp);
  sim::MultipathOptions mp;
  mp.min_rel_amplitude = 0.05;
  mp.max_rel_amplitude = 0.2;
  std::vector<CalibrationSample> samples;
  int64_t t = 1000;
  for (int deg = -150; deg <= 180; deg += 30) {
    const double az = Rad(deg);
    const sim::PathSet paths = sim::RandomMultipath(az, mp, rng);
    for (int i = 0; i < 20; ++i) {
      const sim::PathSet moved = sim::TranslatePaths(paths, Eigen::Vector3d(0.004 * i, 0, 0));
      samples.push_back({simulator.Packet(array, moved, snr_db, t += 10'000'000, rng), az});
    }
  }
  return samples;
}

TEST(CalibrationEstimate, RecoversInjectedOffsetsWithin1Degree) {
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  std::mt19937_64 rng(21);
  const std::vector<std::complex<double>> hw = sim::RandomAntennaGains(4, kPi, rng);
  const CalibrationEstimate est = EstimateCalibration(array, Recording(array, hw, rng));
  ASSERT_TRUE(est.calibration) << est.error;
  EXPECT_EQ(est.groups, 12);
  EXPECT_EQ(est.packets_rejected, 0);
  // The correction undoes the hardware up to one common complex factor.
  const std::complex<double> ref = est.calibration->Gain(0, 0) * hw[0];
  for (int m = 0; m < 4; ++m) {
    const std::complex<double> residual = est.calibration->Gain(m, 0) * hw[static_cast<size_t>(m)] / ref;
    EXPECT_LT(std::abs(Deg(std::arg(residual))), 1.0) << m;
    EXPECT_NEAR(std::abs(residual), 1.0, 0.05) << m;
  }
  RecordProperty("phase_spread_deg", std::to_string(Deg(est.phase_spread_rad)));
}

TEST(CalibrationEstimate, BearingsAfterCorrectionMatchTheUncorruptedCase) {
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  std::mt19937_64 rng(22);
  const std::vector<std::complex<double>> hw = sim::RandomAntennaGains(4, kPi, rng);
  const CalibrationEstimate est = EstimateCalibration(array, Recording(array, hw, rng));
  ASSERT_TRUE(est.calibration) << est.error;
  // Test data: multipath windows seen through clean and corrupted hardware.
  sim::Impairments bad;
  bad.antenna_gain = hw;
  const sim::ChannelSimulator clean_sim(sim::RadioConfig{}, sim::Impairments{});
  const sim::ChannelSimulator bad_sim(sim::RadioConfig{}, bad);
  double worst = 0.0, worst_uncorrected = 0.0;
  for (int trial = 0; trial < 12; ++trial) {
    const double az = Rad(-175.0 + 29.0 * trial);
    const sim::PathSet paths = sim::RandomMultipath(az, sim::MultipathOptions{}, rng);
    std::vector<CsiPacket> clean, corrupted;
    for (int i = 0; i < 10; ++i) {
      const sim::PathSet moved = sim::TranslatePaths(paths, Eigen::Vector3d(0, 0.003 * i, 0));
      std::mt19937_64 noise_a(100 + i), noise_b(100 + i);  // the same noise in both
      clean.push_back(clean_sim.Packet(array, moved, 30.0, 1000 + i * 10'000'000LL, noise_a));
      corrupted.push_back(bad_sim.Packet(array, moved, 30.0, 1000 + i * 10'000'000LL, noise_b));
    }
    const auto reference = BearingOf(clean, array);
    const auto corrected = BearingOf(corrupted, array, testing::OnDemand(), est.calibration);
    const auto uncorrected = BearingOf(corrupted, array);
    ASSERT_TRUE(reference && corrected && uncorrected);
    worst = std::max(worst, AbsDiffDeg(corrected->azimuth_rad, reference->azimuth_rad));
    worst_uncorrected = std::max(worst_uncorrected, AbsDiffDeg(uncorrected->azimuth_rad, reference->azimuth_rad));
  }
  EXPECT_LT(worst, 1.0);
  EXPECT_GT(worst_uncorrected, 10.0);  // the offsets mattered
  RecordProperty("worst_corrected_deg", std::to_string(worst));
}

TEST(CalibrationEstimate, ExactCorrectionGivesExactBearings) {
  // Noise-free: applying 1/h gives the uncorrupted bearing to round-off.
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  std::mt19937_64 rng(23);
  const std::vector<std::complex<double>> hw = sim::RandomAntennaGains(4, kPi, rng);
  std::vector<std::complex<double>> inverse;
  for (const auto& g : hw) inverse.push_back(1.0 / g);
  sim::Impairments bad;
  bad.antenna_gain = hw;
  const sim::ChannelSimulator bad_sim(sim::RadioConfig{}, bad);
  const sim::ChannelSimulator clean_sim(sim::RadioConfig{}, sim::Impairments{});
  const sim::PathSet paths = sim::RandomMultipath(Rad(77.0), sim::MultipathOptions{}, rng);
  const auto a = BearingOf({clean_sim.Packet(array, paths, 1000.0, 1000, rng)}, array);
  const auto b = BearingOf({bad_sim.Packet(array, paths, 1000.0, 1000, rng)}, array, testing::OnDemand(),
                           Calibration::PerAntenna(inverse));
  ASSERT_TRUE(a && b);
  EXPECT_LT(AbsDiffDeg(a->azimuth_rad, b->azimuth_rad), 1e-4);
}

TEST(CalibrationEstimate, PerSubcarrierRecoversAGroupDelayDifference) {
  // Each receive chain with its own group delay: a per-antenna phase slope
  // across subcarriers, which per-subcarrier calibration removes. The
  // simulator applies per-antenna gains only, so corrupt the packets here.
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  std::mt19937_64 rng(24);
  const double delay_s[4] = {0.0, 1.5e-9, -0.8e-9, 0.4e-9};
  std::vector<CalibrationSample> samples = Recording(array, {}, rng, 35.0);
  const std::vector<int>& k = DataSubcarriers(Bandwidth::k80MHz);
  auto corrupt = [&](CsiPacket* p) {
    for (size_t n = 0; n < k.size(); ++n) {
      for (int m = 0; m < 4; ++m) {
        p->h[n * 4 + static_cast<size_t>(m)] *=
            std::polar(1.0f, static_cast<float>(-2.0 * kPi * k[n] * kSubcarrierSpacingHz * delay_s[m] + 0.5 * m));
      }
    }
  };
  for (CalibrationSample& s : samples) corrupt(&s.packet);
  CalibrationEstimateOptions options;
  options.per_subcarrier = true;
  const CalibrationEstimate est = EstimateCalibration(array, samples, options);
  ASSERT_TRUE(est.calibration) << est.error;
  ASSERT_TRUE(est.calibration->per_subcarrier());
  // Residual phase of antenna m against antenna 0 at every tone.
  auto errors = [&](const Calibration& cal) {
    std::vector<double> e;
    for (size_t n = 0; n < k.size(); ++n) {
      for (int m = 1; m < 4; ++m) {
        const double injected =
            -2.0 * kPi * k[n] * kSubcarrierSpacingHz * (delay_s[m] - delay_s[0]) + 0.5 * m;
        const std::complex<double> residual =
            cal.Gain(m, k[n]) / cal.Gain(0, k[n]) * std::polar(1.0, injected);
        e.push_back(std::abs(Deg(std::arg(residual))));
      }
    }
    std::sort(e.begin(), e.end());
    return e;
  };
  const std::vector<double> per_tone = errors(*est.calibration);
  const CalibrationEstimate flat = EstimateCalibration(array, samples);
  ASSERT_TRUE(flat.calibration);
  const std::vector<double> per_antenna = errors(*flat.calibration);
  // The slope (up to +-21 deg across the band) is gone; what is left is the
  // smooth multipath bias of single-tone covariances (measured: median
  // ~1.5 deg, worst ~6 deg with this short recording).
  EXPECT_LT(per_tone[per_tone.size() / 2], 3.0);
  EXPECT_LT(per_tone.back(), 8.0);
  EXPECT_GT(per_antenna.back(), 15.0);
  RecordProperty("median_phase_error_deg", std::to_string(per_tone[per_tone.size() / 2]));
  RecordProperty("worst_phase_error_deg", std::to_string(per_tone.back()));
}

TEST(CalibrationEstimate, RejectsUnusableInput) {
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  EXPECT_FALSE(EstimateCalibration(array, {}).calibration);
  CalibrationSample bad;
  bad.packet.num_rx = 3;
  const CalibrationEstimate e = EstimateCalibration(array, {bad});
  EXPECT_FALSE(e.calibration);
  EXPECT_EQ(e.packets_rejected, 1);
  EXPECT_NE(e.error.find("no usable packets"), std::string::npos);
}

TEST(CalibrationEstimate, FrontendRejectsAMismatchedCalibration) {
  EXPECT_THROW(Frontend(FrontendOptions{}, ArrayGeometry::Square19mm(), Calibration::Identity(3)),
               std::invalid_argument);
}

}  // namespace
}  // namespace viwid::csi
