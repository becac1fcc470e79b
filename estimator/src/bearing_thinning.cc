#include "viwid/estimator/bearing_thinning.h"

#include <cmath>
#include <limits>

#include "viwid/estimator/pose.h"

namespace viwid::est {

int CircularMedoid(const std::vector<double>& angles) {
  int best = -1;
  double best_cost = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < angles.size(); ++i) {
    double cost = 0.0;
    for (size_t j = 0; j < angles.size(); ++j) cost += std::abs(WrapAngle(angles[i] - angles[j]));
    if (cost < best_cost) {
      best_cost = cost;
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace viwid::est
