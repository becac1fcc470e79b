#include "viwid/csi/azimuth_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace viwid::csi {
namespace {

// The refined maximum against a brute-force 0.0005-degree scan.
void CheckAgainstBruteForce(const ArrayGeometry& array, int sources, uint64_t seed) {
  AzimuthSearch search(array, kPi / 180.0, 1e-6);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const double lambda = 0.0575;
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    // W from a few steering vectors with random weights (a realistic s(theta)).
    Eigen::MatrixXcd w = Eigen::MatrixXcd::Zero(array.num_antennas(), 1);
    for (int k = 0; k < sources; ++k) {
      const double az = array.search_center_rad() + array.search_half_width_rad() * uni(rng);
      w.col(0) += (k == 0 ? 1.0 : 0.3) * std::complex<double>(uni(rng), uni(rng)) *
                  array.Steering(az, lambda);
    }
    const double got = search.Maximize(w, lambda);
    // Brute force: 0.05 deg scan, then 0.00005 deg around its best.
    const double lo = array.search_center_rad() - array.search_half_width_rad();
    const double hi = array.search_center_rad() + array.search_half_width_rad();
    double best = lo, best_score = -1.0;
    auto scan = [&](double from, double to, double step) {
      for (double t = std::max(from, lo); t <= std::min(to, hi); t += step) {
        const double s = search.Score(w, lambda, t);
        if (s > best_score) {
          best_score = s;
          best = t;
        }
      }
    };
    const double deg = kPi / 180.0;
    scan(lo, hi, 0.05 * deg);
    scan(best - 0.1 * deg, best + 0.1 * deg, 0.00005 * deg);
    const double got_score = search.Score(w, lambda, got);
    EXPECT_GE(got_score, best_score * (1.0 - 1e-6)) << trial;
    // Where two maxima are nearly equal either is right, and near the
    // endfire of a linear array s is too flat for the angle to be sharp.
    const bool sharp = array.search_half_width_rad() > 3.0 ||
                       std::abs(WrapAngle(best - array.search_center_rad())) < 70.0 * deg;
    if (std::abs(got_score - best_score) < 1e-6 * best_score && sharp) {
      EXPECT_LT(std::abs(WrapAngle(got - best)) / deg, 0.001) << trial;
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

TEST(AzimuthSearch, RefinementMatchesBruteForceSquare) {
  CheckAgainstBruteForce(ArrayGeometry::Square19mm(), 1, 1);
  CheckAgainstBruteForce(ArrayGeometry::Square19mm(), 3, 2);
}

TEST(AzimuthSearch, RefinementMatchesBruteForceLinear) {
  CheckAgainstBruteForce(ArrayGeometry::UniformLinear(4, 0.0288), 1, 3);
  CheckAgainstBruteForce(ArrayGeometry::UniformLinear(4, 0.0288), 2, 4);
}

TEST(AzimuthSearch, GridCoversTheRange) {
  AzimuthSearch square(ArrayGeometry::Square19mm(), kPi / 180.0, 1e-6);
  EXPECT_EQ(square.grid().size(), 360u);
  AzimuthSearch linear(ArrayGeometry::UniformLinear(4, 0.03), kPi / 180.0, 1e-6);
  EXPECT_EQ(linear.grid().size(), 181u);
  EXPECT_NEAR(linear.grid().front(), -kPi / 2, 1e-12);
  EXPECT_NEAR(linear.grid().back(), kPi / 2, 1e-12);
}

TEST(AzimuthSearch, RefusesGridStepsThatWouldMakeTheGridEmptyOrHuge) {
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  for (double step : {0.0, -0.01, 1e-9, 2.0, std::nan("")}) {
    EXPECT_THROW(AzimuthSearch(array, step, 1e-6), std::invalid_argument) << step;
  }
}

TEST(AzimuthSearch, WrapsAroundPlusMinus180) {
  const ArrayGeometry array = ArrayGeometry::Square19mm();
  AzimuthSearch search(array, kPi / 180.0, 1e-6);
  for (double az : {kPi - 0.001, -kPi + 0.002, kPi}) {
    const Eigen::MatrixXcd w = array.Steering(az, 0.0575);
    EXPECT_LT(std::abs(WrapAngle(search.Maximize(w, 0.0575) - az)), 1e-7) << az;
  }
}

}  // namespace
}  // namespace viwid::csi
