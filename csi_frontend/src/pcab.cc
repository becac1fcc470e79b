#include "viwid/csi/pcab.h"

#include <cmath>

namespace viwid::csi {

double EigenQuality(const Eigen::VectorXd& ev) {
  const double total = ev.cwiseMax(0.0).sum();
  if (!(total > 0.0)) return 0.0;
  return std::max(0.0, ev(ev.size() - 1)) / total;
}

PcabEstimator::PcabEstimator(const ArrayGeometry& array, const EstimatorOptions& options)
    : search_(array, options.grid_step_rad, options.refine_tolerance_rad) {}

std::optional<BearingEstimate> PcabEstimator::Estimate(const WindowView& w) {
  if (!w.covariance || w.packet_count <= 0 || !(w.wavelength_m > 0.0)) return std::nullopt;
  const Eigen::MatrixXcd& r = *w.covariance;
  if (!(r.real().trace() > 0.0) || !r.allFinite()) return std::nullopt;
  // Sorted Hermitian eigen-solve; eigenvalues ascending, so U is the last column.
  if (!eigen_.Compute(r)) return std::nullopt;
  const Eigen::Index m = r.rows();
  BearingEstimate e;
  e.azimuth_rad = search_.Maximize(eigen_.vectors().col(m - 1), w.wavelength_m);
  e.quality = EigenQuality(eigen_.values());
  return e;
}

}  // namespace viwid::csi
