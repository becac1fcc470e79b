// What `viwid eval` prints and writes: the estimate's accuracy beside the
// odometry-only baseline, as a text table and as JSON.
#pragma once

#include <optional>
#include <string>

#include "viwid/tool/eval.h"

namespace viwid::tool {

struct EvalReport {
  TrajectoryResult estimate;
  std::optional<TrajectoryResult> odometry;  // the baseline, when --odometry was given
  std::optional<ApResult> aps;               // when --aps-truth and --aps were given
};

// Table: one row per metric, columns "viwid" and (if present) "odometry".
std::string FormatEvalTable(const EvalReport& report);
// JSON: {"estimate": {...}, "odometry": {...}, "aps": {...}}; every block has
// "unaligned", "se3", "se2" with trans_m / trans_xy_m / rot_deg statistics
// (n, mean, rmse, median, p90, p99, max), and "rpe".
std::string FormatEvalJson(const EvalReport& report);

}  // namespace viwid::tool
