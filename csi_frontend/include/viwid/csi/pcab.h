// PCAB (paper §III-A, DESIGN §4): the principal eigenvector U of the window
// covariance R = sum_i sum_n x_n x_n^H, and the azimuth maximizing
// |a(theta)^H U|. R is blind to the per-packet common phase and STO slope
// (shared by all antennas), so no sanitization is needed.
#pragma once

#include "viwid/csi/azimuth_search.h"
#include "viwid/csi/bearing_estimator.h"
#include "viwid/csi/hermitian_eigen.h"

namespace viwid::csi {

class PcabEstimator : public BearingEstimator {
 public:
  PcabEstimator(const ArrayGeometry& array, const EstimatorOptions& options);
  std::optional<BearingEstimate> Estimate(const WindowView& w) override;

 private:
  AzimuthSearch search_;
  HermitianEigen eigen_;
};

// lambda_max / sum(lambda) of ascending eigenvalues (negatives from
// round-off count as 0); 0 if there is no power.
double EigenQuality(const Eigen::VectorXd& ascending_eigenvalues);

}  // namespace viwid::csi
