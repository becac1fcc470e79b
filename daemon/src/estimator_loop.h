// Internal: the estimator thread. Owns the Pipeline; pops the ingest queue,
// pushes poses/bearings/maps to the egress queue, runs control commands,
// refreshes the snapshots the other threads read, and on stop drains the
// queue within a bound, flushes the reordering buffer and takes the final map.
#pragma once

#include <memory>

#include "runtime.h"
#include "viwid/daemon/pipeline.h"

namespace viwid::daemon {

struct EstimatorLoopOptions {
  std::chrono::milliseconds drain_budget{500};  // at shutdown
  double map_interval_s = 1.0;                  // publish + snapshot the AP map
};

void RunEstimator(Runtime* rt, std::unique_ptr<Pipeline> pipeline,
                  const EstimatorLoopOptions& options);

}  // namespace viwid::daemon
