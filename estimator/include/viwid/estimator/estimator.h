// The fixed-lag WiFi-bearing + odometry smoother (DESIGN §5).
//
// Public interface used by the daemon and the tools. Single-threaded: the
// caller serializes all calls (the daemon runs it on its estimator thread).
// Inputs must arrive in sensor-time order per kind; the daemon's reordering
// buffer guarantees it. Bearings may refer to times between odometry samples.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "viwid/estimator/options.h"
#include "viwid/estimator/types.h"

namespace viwid::est {

// Why an input was not used (counted by the daemon per reason).
enum class InputResult {
  kAccepted,
  kBuffered,           // bearing kept until its AP is initialized / its time is covered
  kRejectedOutOfOrder, // older than what was already processed
  kRejectedNoOdometry, // bearing before any odometry
  kRejectedGated,      // gross outlier against the current estimate
  kRejectedTooManyAps, // the AP limit is reached
  kRejectedInvalid,    // non-finite or otherwise unusable values
  kRejectedLowRssi,    // bearing below EstimatorOptions::min_rssi_dbm
};
const char* ToString(InputResult r);

struct EstimatorStats {
  uint64_t solves = 0;
  uint64_t solve_failures = 0;
  double last_solve_ms = 0.0;
  uint32_t last_solve_iterations = 0;
  uint32_t window_keyframes = 0;
  double window_span_s = 0.0;
  uint32_t num_aps = 0;
  uint32_t num_aps_active = 0;
  uint32_t prior_dimension = 0;
  uint32_t num_parameter_blocks = 0;
  uint32_t num_residual_blocks = 0;
  uint64_t bearings_accepted = 0;
  uint64_t bearings_gated = 0;
  uint64_t keyframes_marginalized = 0;
  // Successful solves after which the newest keyframe's covariance could not
  // be computed (the Jacobian not finite, H rank deficient / not positive
  // definite): the published covariance is unknown until the next solve.
  uint64_t pose_covariance_unavailable = 0;
  // Buffering APs (no position yet) dropped from a full table to make room
  // for a new AP identity (ap_eviction.h).
  uint64_t aps_evicted = 0;
};

struct EstimatorTuning;  // tuning.h: internal tunables (tests, benchmarks)
class Smoother;          // smoother.h: the engine (diagnostics for tests)

class Estimator {
 public:
  explicit Estimator(const EstimatorOptions& options);
  Estimator(const EstimatorOptions& options, const EstimatorTuning& tuning);
  ~Estimator();
  Estimator(const Estimator&) = delete;
  Estimator& operator=(const Estimator&) = delete;

  // Adds one odometry sample; may create a keyframe and run a solve. Returns the
  // pose to publish for this sample (newest keyframe composed with odometry since).
  PoseOutput AddOdometry(const OdometrySample& sample, InputResult* result = nullptr);
  InputResult AddBearing(const BearingMeasurement& bearing);

  // map <- odom correction as of the last solve.
  Eigen::Isometry3d MapToOdom() const;
  // Corrects an odometry pose with the current map <- odom (cheap; thread owner only).
  PoseOutput CorrectedPose(const OdometrySample& sample) const;
  // Optimized keyframe poses in the window (t_ns, map_T_body), oldest first.
  std::vector<std::pair<int64_t, Eigen::Isometry3d>> WindowPoses() const;

  std::vector<ApEstimate> ApMap() const;
  // Known APs (from a checkpoint): used as priors with their covariance.
  void LoadApMap(const std::vector<ApEstimate>& aps);
  // Forget the trajectory; keep_map keeps the APs as priors.
  void Reset(bool keep_map);

  EstimatorStats Stats() const;
  const EstimatorOptions& options() const;

  // Runs one solve with up to max_iterations (no time budget): the batch
  // reference calls it once after the last input.
  void SolveFully(int max_iterations);
  // The engine, for diagnostics in tests and benchmarks.
  const Smoother& smoother() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace viwid::est
