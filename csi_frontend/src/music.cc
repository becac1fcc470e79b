#include "viwid/csi/music.h"

#include <algorithm>

#include "viwid/csi/pcab.h"

namespace viwid::csi {

MusicEstimator::MusicEstimator(const ArrayGeometry& array, const EstimatorOptions& options)
    : search_(array, options.grid_step_rad, options.refine_tolerance_rad),
      threshold_(options.music_signal_threshold) {}

std::optional<BearingEstimate> MusicEstimator::Estimate(const WindowView& w) {
  if (!w.covariance || w.packet_count <= 0 || !(w.wavelength_m > 0.0)) return std::nullopt;
  const Eigen::MatrixXcd& r = *w.covariance;
  if (!(r.real().trace() > 0.0) || !r.allFinite()) return std::nullopt;
  if (!eigen_.Compute(r)) return std::nullopt;
  const Eigen::VectorXd& ev = eigen_.values();
  const Eigen::Index m = r.rows();
  const double lmax = ev(m - 1);
  int p = 0;
  for (Eigen::Index i = 0; i < m; ++i) p += ev(i) >= threshold_ * lmax ? 1 : 0;
  p = std::clamp(p, 1, static_cast<int>(std::max<Eigen::Index>(1, m - 1)));
  last_sources_ = p;
  BearingEstimate e;
  e.azimuth_rad = search_.Maximize(eigen_.vectors().rightCols(p), w.wavelength_m);
  e.quality = EigenQuality(ev);
  return e;
}

}  // namespace viwid::csi
