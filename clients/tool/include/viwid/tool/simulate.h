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

#include "viwid/sim/csi_stream.h"
#include "viwid/sim/scenario.h"
#include "viwid/sim/stats.h"
#include "viwid/v1/envelope.pb.h"
#include "viwid/v1/recording.pb.h"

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
                                          const BearingErrorTarget& target, double tolerance = 0.02,
                                          int max_iterations = 12);

// Scales every drift parameter of the configured odometry kind by `factor`.
void ScaleOdometryDrift(sim::OdometrySpec* spec, double factor);

// The odometry messages of a run (with the increment covariance when the
// simulator gives one).
std::vector<v1::Envelope> OdometryEnvelopes(const sim::SimulatedRun& run);

// The robot-side messages of a run in bearing mode: odometry and bearings,
// in time order.
std::vector<v1::Envelope> BearingModeEnvelopes(const sim::SimulatedRun& run);

struct RecordingCounts {
  uint64_t odometry = 0, bearings = 0, csi = 0, csi_below_sensitivity = 0;
  uint64_t bytes = 0;
};

// Writes the run as a recording: odometry + bearings, or (csi set) odometry
// + raw CSI streamed from the channel simulator (never all in memory).
// Throws std::runtime_error on a write error.
RecordingCounts WriteSimulatedRecording(const sim::SimulatedRun& run,
                                        const sim::CsiStreamOptions* csi, const std::string& path,
                                        const v1::RecordingHeader& header);

// The 802.11 channel used for a bandwidth: 36 (20 MHz), 38 (40), 42 (80).
int ChannelForBandwidth(int mhz);

}  // namespace viwid::tool
