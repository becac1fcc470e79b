// Best 2D rigid fit of an estimated track to the truth, for the soak's
// diagnosis of a slice whose error grew.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace viwid::daemon::bench {

// The slice's estimate against the truth after the best 2D rigid fit
// (closed-form Procrustes): separates a drifted map frame (large rotation /
// translation, small aligned error) from a locally worse estimate.
struct Alignment {
  double yaw_deg = NAN, shift_m = NAN, aligned_median_m = NAN;
};
Alignment AlignSe2(const std::vector<Eigen::Vector2d>& est,
                   const std::vector<Eigen::Vector2d>& truth);

}  // namespace viwid::daemon::bench
