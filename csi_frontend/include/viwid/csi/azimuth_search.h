// Azimuth search shared by the estimators: maximize
//   s(theta) = || W^H a(theta) ||^2      (W: M x P)
// over the array's azimuth range. PCAB uses W = U (principal eigenvector),
// MUSIC the signal subspace (|| E_n^H a ||^2 = M - || E_s^H a ||^2 since
// |a_m| = 1), the 2D-FFT baseline the delay-bin columns of its peak.
//
// Coarse: s on the grid (grid_step, 1 deg by default) from real float
// products (A^H W split into real and imaginary parts; only the argmax is
// used, so float is plenty). Refinement, in double: the vertex of the
// parabola through the best grid point and its neighbours (s is smooth on
// the scale of the beam, tens of degrees for these arrays), then one Newton
// step theta -= s'/s'' with the analytic derivatives
//   z = W^H a, a_m' = j k p_m a_m, a_m'' = (j k q_m - k^2 p_m^2) a_m,
//   p_m = -x_m sin(theta) + y_m cos(theta), q_m = -x_m cos(theta) - y_m sin(theta),
//   s' = 2 Re(z^H z'),  s'' = 2 (|z'|^2 + Re(z^H z'')),
// which leaves an error far below 0.001 deg. Where the parabola is not
// concave or Newton leaves the cell (flat or multi-modal cell, range ends
// of linear arrays) a golden-section search on +-1 step to `tolerance`
// takes over.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "viwid/csi/array_geometry.h"

namespace viwid::csi {

class AzimuthSearch {
 public:
  // The accepted coarse grid steps: the grid holds one steering vector per
  // cell, so below the minimum it grows without use (the refinement already
  // reaches well under 0.1 deg) and above the maximum it misses peaks.
  static constexpr double kMinGridStepRad = 1e-4;
  static constexpr double kMaxGridStepRad = 0.5;
  static bool IsValidGridStep(double step_rad) {
    return step_rad >= kMinGridStepRad && step_rad <= kMaxGridStepRad;  // false for NaN
  }

  // Throws std::invalid_argument when !IsValidGridStep(grid_step_rad).
  AzimuthSearch(const ArrayGeometry& array, double grid_step_rad, double tolerance_rad);

  const std::vector<double>& grid() const { return grid_; }
  double step() const { return step_; }
  // Steering matrix of the grid at this wavelength (M x G), cached.
  const Eigen::MatrixXcd& GridSteering(double wavelength_m);

  // s on the grid (G values).
  const Eigen::VectorXf& GridScores(const Eigen::MatrixXcd& w, double wavelength_m);
  // |a(theta_g)^H w_t|^2 for every grid azimuth g and column t of w, added
  // to *power (G x T, resized and zeroed if its shape differs): one real
  // float GEMM [Br Bi] [Wr Wi; Wi -Wr] (the 2D-FFT's angle axis).
  void AddColumnPowers(const Eigen::MatrixXcd& w, double wavelength_m, Eigen::MatrixXf* power);
  // Best azimuth (wrapped) and optionally its score.
  double Maximize(const Eigen::MatrixXcd& w, double wavelength_m, double* score = nullptr);
  // Refinement around grid index g given the grid scores of the same W.
  double Refine(const Eigen::MatrixXcd& w, double wavelength_m, int g,
                const Eigen::Ref<const Eigen::VectorXf>& grid_scores,
                double* score = nullptr) const;
  // Golden-section maximization on [center - step, center + step] (clipped
  // to the range of ambiguous arrays).
  double GoldenRefine(const Eigen::MatrixXcd& w, double wavelength_m, double center,
                      double* score = nullptr) const;
  // s(theta) itself.
  double Score(const Eigen::MatrixXcd& w, double wavelength_m, double azimuth_rad) const;
  // One Newton step from theta; false if s'' >= 0 there.
  bool NewtonStep(const Eigen::MatrixXcd& w, double wavelength_m, double theta, double* next) const;

 private:
  void EnsureWavelength(double wavelength_m);

  ArrayGeometry array_;
  double step_;
  double tolerance_;
  bool full_circle_;
  double lo_, hi_;  // range ends (ambiguous arrays)
  std::vector<double> grid_;
  double cached_wavelength_ = 0.0;
  Eigen::MatrixXcd steering_;       // M x G
  Eigen::MatrixXf steering_split_;  // G x 2M: [Re A^T, Im A^T]
  Eigen::MatrixXd positions_;       // 2 x M
  Eigen::MatrixXf w_split_;         // 2M x 2T scratch
  Eigen::MatrixXf product_;         // G x 2T scratch
  Eigen::VectorXf column_;          // G scratch
  Eigen::VectorXf power_;           // G, the result of GridScores
};

}  // namespace viwid::csi
