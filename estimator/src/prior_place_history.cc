// Repeated places of an AP's marginalized bearings (prior_place_history.h).
#include "viwid/estimator/prior_place_history.h"

#include <algorithm>
#include <cmath>

namespace viwid::est {

double PriorPlaceHistory::InflationAndRecord(const Eigen::Vector2d& place, int64_t t_ns,
                                             const PriorPlaceOptions& options) {
  if (!(options.radius_m > 0.0)) return 1.0;
  const double memory_ns = options.memory_s * 1e9;
  while (!entries_.empty() && static_cast<double>(t_ns - entries_.front().t_ns) > memory_ns)
    entries_.pop_front();
  int near = 0;
  for (const Entry& e : entries_) near += (e.place - place).norm() < options.radius_m;
  entries_.push_back({place, t_ns});
  while (static_cast<int>(entries_.size()) > std::max(options.max_entries, 1)) entries_.pop_front();
  return std::sqrt(1.0 + near);
}

}  // namespace viwid::est
