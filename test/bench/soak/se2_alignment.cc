#include "se2_alignment.h"

#include <Eigen/Geometry>
#include <cmath>

#include "bench_measure.h"

namespace viwid::daemon::bench {

Alignment AlignSe2(const std::vector<Eigen::Vector2d>& est,
                   const std::vector<Eigen::Vector2d>& truth) {
  Alignment a;
  if (est.size() < 3) return a;
  Eigen::Vector2d me = Eigen::Vector2d::Zero(), mt = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < est.size(); ++i) {
    me += est[i];
    mt += truth[i];
  }
  me /= static_cast<double>(est.size());
  mt /= static_cast<double>(est.size());
  double sxx = 0, sxy = 0;  // sum of dot and cross products of the centred points
  for (size_t i = 0; i < est.size(); ++i) {
    const Eigen::Vector2d e = est[i] - me, t = truth[i] - mt;
    sxx += e.dot(t);
    sxy += e.x() * t.y() - e.y() * t.x();
  }
  const double yaw = std::atan2(sxy, sxx);
  const Eigen::Rotation2Dd r(yaw);
  const Eigen::Vector2d shift = mt - r * me;
  std::vector<double> err;
  for (size_t i = 0; i < est.size(); ++i) err.push_back((r * est[i] + shift - truth[i]).norm());
  a.yaw_deg = yaw * 180.0 / M_PI;
  a.shift_m = (shift + r * me - me).norm();  // displacement of the slice's centroid
  a.aligned_median_m = Percentile(err, 0.5);
  return a;
}

}  // namespace viwid::daemon::bench
