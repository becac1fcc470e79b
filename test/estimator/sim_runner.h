// Feeds a simulated run (viwid::sim) through an Estimator in sensor-time
// order and scores the ONLINE estimate: the pose as published by AddOdometry
// at each odometry sample, against the truth at that instant. Shared by the
// nonlinear tests and the accuracy benchmark.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "viwid/estimator/estimator.h"
#include "viwid/estimator/tuning.h"
#include "viwid/sim/scenario.h"

namespace viwid::est::testing {

struct TrajectoryScore {
  double median_xy_m = 0.0;
  double p90_xy_m = 0.0;
  double max_xy_m = 0.0;
  double median_xy_aligned_m = 0.0;  // after the best SE(2) alignment (umeyama, no scale)
  double p90_xy_aligned_m = 0.0;
  double median_yaw_deg = 0.0;
  double p90_yaw_deg = 0.0;
  size_t samples = 0;
};

// Scores poses against the truth at the same index.
TrajectoryScore ScoreTrajectory(const std::vector<Eigen::Isometry3d>& truth,
                                const std::vector<Eigen::Isometry3d>& estimate);

struct RunResult {
  TrajectoryScore online;     // published pose at every odometry sample
  TrajectoryScore keyframes;  // final window / batch keyframes (batch: the offline optimum)
  TrajectoryScore odometry;   // odometry alone, same samples
  // Each keyframe's estimate when it left the window, then the final window
  // (tuning.log_marginalized_poses): the fixed-lag smoother's trajectory.
  TrajectoryScore fixed_lag;
  std::vector<double> solve_ms;  // one per solve
  EstimatorStats stats;
  std::vector<double> ap_errors_m;  // horizontal error per AP (initialized ones), final map
  int aps_initialized = 0;
  double wall_s = 0.0;
  uint64_t max_prior_dim = 0;
};

// Runs the whole scenario. batch_final_iterations > 0: after the last input
// solve once more with that many iterations and score the keyframes (batch).
RunResult RunScenario(const sim::SimulatedRun& run, const EstimatorOptions& options,
                      const EstimatorTuning& tuning, int batch_final_iterations = 0);

// The simulator's samples as the estimator's inputs.
BearingMeasurement ToBearing(const sim::SimulatedBearing& b);
OdometrySample ToOdometry(const sim::OdometrySample& s);

// Feeds the run in sensor-time order (bearings up to an odometry instant go
// in before it); after each odometry sample calls on_sample(index, published
// pose, wall time of that AddOdometry call in ms).
void Feed(const sim::SimulatedRun& run, Estimator* est,
          const std::function<void(size_t, const PoseOutput&, double)>& on_sample);

// Options with the run's array mounting.
EstimatorOptions OptionsFor(const sim::SimulatedRun& run);

double Percentile(std::vector<double> v, double p);

}  // namespace viwid::est::testing
