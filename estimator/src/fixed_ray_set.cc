// An AP's spread set of fixed-pose rays (fixed_ray_set.h).
#include "viwid/estimator/fixed_ray_set.h"

#include <algorithm>
#include <limits>

namespace viwid::est {
namespace {

Eigen::Vector2d RayOrigin(const FixedRay& r) {
  return Eigen::Vector2d(r.world_T_array.translation().head<2>());
}

}  // namespace

void AddFixedRay(std::vector<FixedRay>* rays, const FixedRay& ray, double min_spacing_m,
                 int max_rays) {
  for (const FixedRay& r : *rays) {
    if ((RayOrigin(r) - RayOrigin(ray)).norm() < min_spacing_m) return;
  }
  rays->push_back(ray);
  ThinFixedRays(rays, max_rays);
}

void ThinFixedRays(std::vector<FixedRay>* rays, int max_rays) {
  const int cap = std::max(max_rays, 2);
  while (static_cast<int>(rays->size()) > cap) {
    double best = std::numeric_limits<double>::infinity();
    size_t drop = 0;
    for (size_t i = 0; i < rays->size(); ++i) {
      for (size_t j = i + 1; j < rays->size(); ++j) {
        const double d = (RayOrigin((*rays)[i]) - RayOrigin((*rays)[j])).norm();
        if (d < best) {
          best = d;
          drop = (*rays)[i].t_ns <= (*rays)[j].t_ns ? i : j;
        }
      }
    }
    rays->erase(rays->begin() + static_cast<long>(drop));
  }
}

}  // namespace viwid::est
