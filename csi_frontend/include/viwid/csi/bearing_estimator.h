// The interface every bearing algorithm implements (PCAB, and the 2D-FFT and
// MUSIC baselines), and the window data they see.
#pragma once

#include <deque>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "viwid/csi/array_geometry.h"
#include "viwid/csi/packet_check.h"

namespace viwid::csi {

enum class Algorithm { kPcab, kFft2d, kMusic };
enum class Fft2dPeak { kStrongest, kEarliestStrong };
const char* ToString(Algorithm a);

// Settings of the algorithms (a subset of FrontendOptions).
struct EstimatorOptions {
  double grid_step_rad = kPi / 180.0;       // coarse search step
  double refine_tolerance_rad = 1e-5;       // golden-section stop (~0.0006 deg)
  Fft2dPeak fft2d_peak = Fft2dPeak::kStrongest;
  double fft2d_earliest_threshold_db = 3.0; // "strong": within this of the peak
  int fft2d_delay_oversample = 1;           // zero-padding factor of the delay FFT
  double fft2d_max_delay_s = 400e-9;        // scanned delays |tau| <= this; <= 0: all bins
  // MUSIC: signal subspace = eigenvalues >= threshold * lambda1, at least 1,
  // at most M-1 (with 1 source MUSIC's peak equals PCAB's).
  double music_signal_threshold = 0.5;
};

// One transmitter's window as the estimators see it.
struct WindowView {
  const Eigen::MatrixXcd* covariance = nullptr;  // sum of the packets' R_i
  int packet_count = 0;
  double wavelength_m = 0.0;                     // centre wavelength
  const std::deque<CsiMatrix>* csi = nullptr;    // only if needs_csi()
};

struct BearingEstimate {
  double azimuth_rad = 0.0;  // array frame, (-pi, pi]
  double quality = 0.0;      // lambda1 / sum(lambda) of the window covariance
};

class BearingEstimator {
 public:
  virtual ~BearingEstimator() = default;
  // Whether the window must keep each packet's calibrated CSI (2D-FFT).
  virtual bool needs_csi() const { return false; }
  // nullopt when the window carries no usable signal (e.g. zero power).
  virtual std::optional<BearingEstimate> Estimate(const WindowView& w) = 0;
};

std::unique_ptr<BearingEstimator> MakeBearingEstimator(Algorithm a, const ArrayGeometry& array,
                                                       const EstimatorOptions& options);

}  // namespace viwid::csi
