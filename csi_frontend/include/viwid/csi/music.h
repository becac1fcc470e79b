// MUSIC baseline on the PCAB window covariance: the pseudo-spectrum
// 1 / || E_n^H a(theta) ||^2 with E_n the noise subspace of the sorted
// eigen-solve. Because |a_m| = 1, || E_n^H a ||^2 = M - || E_s^H a ||^2, so
// its peak is the maximum of || E_s^H a ||^2 over the signal subspace E_s
// (P eigenvectors with lambda >= music_signal_threshold * lambda_max,
// 1 <= P <= M-1). With P = 1 the result equals PCAB's. The default
// threshold 0.5 is the best of 0.1 / 0.25 / 0.5 in csi_accuracy: with four
// antennas and 4..7 paths the covariance is nearly full rank, and smaller
// thresholds give arbitrary peaks (90th percentile > 100 deg).
#pragma once

#include "viwid/csi/azimuth_search.h"
#include "viwid/csi/bearing_estimator.h"
#include "viwid/csi/hermitian_eigen.h"

namespace viwid::csi {

class MusicEstimator : public BearingEstimator {
 public:
  MusicEstimator(const ArrayGeometry& array, const EstimatorOptions& options);
  std::optional<BearingEstimate> Estimate(const WindowView& w) override;
  int last_num_sources() const { return last_sources_; }

 private:
  AzimuthSearch search_;
  double threshold_;
  HermitianEigen eigen_;
  int last_sources_ = 0;
};

}  // namespace viwid::csi
