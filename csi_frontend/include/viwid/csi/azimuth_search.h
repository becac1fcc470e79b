// Azimuth search shared by the estimators: maximize
//   s(theta) = || W^H a(theta) ||^2      (W: M x P)
// over the array's azimuth range: a coarse grid (grid_step) as one matrix
// product W^H A, then golden-section refinement inside the best cell's two
// neighbours to `tolerance`. PCAB uses W = U (principal eigenvector), MUSIC
// the signal subspace (|| E_n^H a ||^2 = M - || E_s^H a ||^2 since |a_m| = 1),
// the 2D-FFT baseline the delay-bin columns of its peak.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "viwid/csi/array_geometry.h"

namespace viwid::csi {

class AzimuthSearch {
 public:
  AzimuthSearch(const ArrayGeometry& array, double grid_step_rad, double tolerance_rad);

  const std::vector<double>& grid() const { return grid_; }
  // Steering matrix of the grid at this wavelength (M x G), cached.
  const Eigen::MatrixXcd& GridSteering(double wavelength_m);

  // Best azimuth (wrapped) and optionally its score.
  double Maximize(const Eigen::MatrixXcd& w, double wavelength_m, double* score = nullptr);
  // Golden-section refinement around grid azimuth `coarse` (+- one step,
  // clipped to the range of ambiguous arrays).
  double Refine(const Eigen::MatrixXcd& w, double wavelength_m, double coarse,
                double* score = nullptr) const;
  // s(theta) itself.
  double Score(const Eigen::MatrixXcd& w, double wavelength_m, double azimuth_rad) const;

 private:
  ArrayGeometry array_;
  double step_;
  double tolerance_;
  bool full_circle_;
  double lo_, hi_;  // range ends (ambiguous arrays)
  std::vector<double> grid_;
  double cached_wavelength_ = 0.0;
  Eigen::MatrixXcd steering_;
  Eigen::MatrixXd positions_;  // 2 x M
};

}  // namespace viwid::csi
