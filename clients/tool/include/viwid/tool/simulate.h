// `viwid simulate`: a scenario of the simulator (viwid_sim) as files — a
// recording of what the robot would send (odometry + bearings, or odometry +
// raw CSI), ground truth and odometry as TUM, the true APs as CSV.
//
// All outputs share the simulator's world frame, in which the odometry frame
// coincides with the world at the first pose; so `viwid eval` without
// alignment compares like with like.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "viwid/sim/scenario.h"
#include "viwid/sim/stats.h"
#include "viwid/v1/envelope.pb.h"

namespace viwid::tool {

// Requested bearing-error statistics (|error|, degrees). The simulator's
// error model is scaled until its median and 90th percentile match.
struct BearingErrorTarget {
  double median_deg = 0.0;
  double p90_deg = 0.0;
};

struct BearingCalibration {
  double core_scale = 1.0;  // applied to bias, core sigma and in-stretch noise
  double bad_scale = 1.0;   // applied to bad-stretch offsets and their drift
  int iterations = 0;
  sim::BearingErrorStats stats;  // of the final run
};

// Scales config->bearing so that the simulated run's |bearing error| median
// and 90th percentile are within `tolerance` (relative) of the target; runs
// the simulator a few times (deterministic for the config's seed). Throws
// std::runtime_error when the target cannot be reached (e.g. p90 < median).
BearingCalibration CalibrateBearingErrors(sim::ScenarioConfig* config,
                                          const BearingErrorTarget& target,
                                          double tolerance = 0.02, int max_iterations = 12);

// Scales every drift parameter of the configured odometry kind by `factor`.
void ScaleOdometryDrift(sim::OdometrySpec* spec, double factor);

// The robot-side messages of a run in bearing mode: odometry (with the
// increment covariance when the simulator gives one) and bearings, in time
// order.
std::vector<v1::Envelope> BearingModeEnvelopes(const sim::SimulatedRun& run);

}  // namespace viwid::tool
