// An AP's fixed-pose rays (factors/fixed_ray_factor.h) kept as a spatially
// spread set: successive rays from one place are strongly correlated
// (DESIGN §6), so a ray within the minimum spacing of one already kept is
// not added, and beyond the cap the older ray of the closest pair goes. The
// marginalization adds rays; the AP life cycle tightens the cap when the AP
// matures.
#pragma once

#include <vector>

#include "viwid/estimator/factors/fixed_ray_factor.h"

namespace viwid::est {

// Adds ray unless its origin is within min_spacing_m of a kept ray's, then
// thins to max_rays.
void AddFixedRay(std::vector<FixedRay>* rays, const FixedRay& ray, double min_spacing_m,
                 int max_rays);
// Drops rays (the older of the closest pair) down to max(max_rays, 2).
void ThinFixedRays(std::vector<FixedRay>* rays, int max_rays);

}  // namespace viwid::est
