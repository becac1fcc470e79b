// Scores of one run for viwid_bench_validation: the online (published)
// trajectory against the ground truth without alignment, the pose's other
// degrees of freedom (tilt, height, yaw), the SE(2)-aligned error, and the
// AP map.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "viwid/tool/eval.h"
#include "viwid/tool/tum.h"

namespace viwid::est::bench {

struct RunScore {
  double xy_median = 0, xy_p90 = 0, xy_max = 0;  // unaligned XY error, m
  double se2_median = 0, se2_p90 = 0;            // after SE(2) alignment, m
  double yaw_median_deg = 0;                     // |yaw error|, unaligned
  double tilt_p90_deg = 0;                       // angle between the body z axes
  double z_p90_m = 0;                            // |z error|
  // Per matched estimate pose: time and XY error (recovery comparisons).
  std::vector<int64_t> t_ns;
  std::vector<double> xy_err;
};

RunScore ScoreTrajectory(const tool::Trajectory& groundtruth, const tool::Trajectory& estimate);

struct MapScore {
  int found = 0;        // true APs with an estimate
  double xy_median = 0;  // m
  double xy_max = 0;
  double z_max = 0;  // |height error| at most, m
};
MapScore ScoreMap(const std::vector<tool::ApPosition>& truth,
                  const std::vector<tool::ApPosition>& estimate);

}  // namespace viwid::est::bench
