#include "viwid/csi/azimuth_search.h"

#include <algorithm>
#include <cmath>

namespace viwid::csi {

AzimuthSearch::AzimuthSearch(const ArrayGeometry& array, double grid_step_rad,
                             double tolerance_rad)
    : array_(array), step_(grid_step_rad), tolerance_(tolerance_rad) {
  const double c = array.search_center_rad(), hw = array.search_half_width_rad();
  full_circle_ = hw >= kPi - 1e-12;
  lo_ = c - hw;
  hi_ = c + hw;
  // Full circle: G cells covering 2 pi exactly (no duplicate end point).
  // Half plane: both ends included.
  const int cells = std::max(4, static_cast<int>(std::ceil(2.0 * hw / step_ - 1e-9)));
  step_ = 2.0 * hw / cells;
  const int g_count = full_circle_ ? cells : cells + 1;
  for (int g = 0; g < g_count; ++g) grid_.push_back(lo_ + g * step_);
  positions_.resize(2, array.num_antennas());
  for (int m = 0; m < array.num_antennas(); ++m) positions_.col(m) = array.positions()[m];
}

const Eigen::MatrixXcd& AzimuthSearch::GridSteering(double wavelength_m) {
  if (steering_.size() == 0 || std::abs(wavelength_m - cached_wavelength_) > 1e-12 * wavelength_m) {
    steering_ = array_.SteeringMatrix(grid_, wavelength_m);
    cached_wavelength_ = wavelength_m;
  }
  return steering_;
}

double AzimuthSearch::Score(const Eigen::MatrixXcd& w, double wavelength_m,
                            double azimuth_rad) const {
  const double k = 2.0 * kPi / wavelength_m;
  const Eigen::Vector2d u(std::cos(azimuth_rad), std::sin(azimuth_rad));
  const Eigen::VectorXd phase = k * (positions_.transpose() * u);
  Eigen::VectorXcd a(phase.size());
  for (Eigen::Index m = 0; m < phase.size(); ++m) a(m) = std::polar(1.0, phase(m));
  return (w.adjoint() * a).squaredNorm();
}

double AzimuthSearch::Refine(const Eigen::MatrixXcd& w, double wavelength_m, double coarse,
                             double* score) const {
  double a = coarse - step_, b = coarse + step_;
  if (!full_circle_) {
    a = std::max(a, lo_);
    b = std::min(b, hi_);
  }
  // Golden-section search for the maximum of s on [a, b].
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - r * (b - a), x2 = a + r * (b - a);
  double f1 = Score(w, wavelength_m, x1), f2 = Score(w, wavelength_m, x2);
  while (b - a > tolerance_) {
    if (f1 < f2) {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + r * (b - a);
      f2 = Score(w, wavelength_m, x2);
    } else {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - r * (b - a);
      f1 = Score(w, wavelength_m, x1);
    }
  }
  double best = 0.5 * (a + b);
  double best_score = Score(w, wavelength_m, best);
  // Never return worse than the grid point itself (flat or multi-modal cell).
  const double coarse_score = Score(w, wavelength_m, coarse);
  if (coarse_score > best_score) {
    best = coarse;
    best_score = coarse_score;
  }
  if (score) *score = best_score;
  return WrapAngle(best);
}

double AzimuthSearch::Maximize(const Eigen::MatrixXcd& w, double wavelength_m, double* score) {
  const Eigen::MatrixXcd& a = GridSteering(wavelength_m);
  // s on the grid: column norms of W^H A (P x G).
  const Eigen::RowVectorXd s = (w.adjoint() * a).colwise().squaredNorm();
  Eigen::Index best = 0;
  s.maxCoeff(&best);
  return Refine(w, wavelength_m, grid_[static_cast<size_t>(best)], score);
}

}  // namespace viwid::csi
