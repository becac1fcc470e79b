// Simulated robot input for the daemon's tests and benchmark: a viwid_sim run
// (truth, drifting odometry, AP positions) turned into the envelopes a robot
// would send — odometry plus either ready-made bearings (the simulator's
// realistic bearing-error model) or raw CSI synthesized by viwid_channel_sim
// (image-source multipath in the floor's walls) for the daemon's own frontend.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "viwid/sim/scenario.h"
#include "viwid/v1/envelope.pb.h"

namespace viwid::daemon::testing {

struct FeedOptions {
  double duration_s = 60.0;
  uint64_t seed = 1;
  sim::OdometryKind odometry = sim::OdometryKind::kWheelLike;
  double odometry_rate_hz = 50.0;
  double odometry_drift_scale = 1.0;  // multiplies the preset's drift parameters
  // Bearing errors: the simulator's realistic model (DESIGN §6) scaled by
  // this factor (1 = realistic, 0 = exact bearings).
  double bearing_error_scale = 1.0;
  bool csi = false;                 // raw CSI instead of bearings
  double csi_packets_per_s = 40.0;  // per AP
  double csi_snr_db = 25.0;
};

struct Feed {
  sim::SimulatedRun run;
  std::vector<v1::Envelope> envelopes;            // sorted by sensor time
  std::map<int64_t, Eigen::Isometry3d> truth;     // world_T_body per odometry time
  std::map<int64_t, Eigen::Isometry3d> odometry;  // odom_T_body per odometry time
  size_t num_odometry = 0;
};

Feed MakeFeed(const FeedOptions& options);

// The robot-side envelope of one odometry sample.
v1::Envelope OdometryEnvelope(const sim::OdometrySample& s);
// The robot-side envelope of one simulated bearing.
v1::Envelope BearingEnvelope(const sim::SimulatedBearing& b);

// Raw CSI of the run's APs as the 19 mm square array receives it at any
// time: image sources of each AP in the floor's outer walls, floor and
// ceiling (viwid_channel_sim), receiver noise and per-packet phase offsets.
class CsiSynthesizer {
 public:
  // bandwidth_mhz 20 (channel 36, 52 tones) or 80 (channel 42, 234 tones).
  CsiSynthesizer(const sim::SimulatedRun& run, int bandwidth_mhz, double snr_db, uint64_t seed);
  ~CsiSynthesizer();
  v1::Envelope Packet(size_t ap, int64_t t_ns);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The ArrayConfig + estimator settings that match the simulated robot, as
// DaemonConfig text (square 19 mm array, the run's mounting).
std::string MatchingConfigText(const sim::SimulatedRun& run);

// XY errors (m) of poses keyed by sensor time against the truth.
struct XyErrors {
  double median = 0.0;
  double p90 = 0.0;
  size_t count = 0;
};
XyErrors CompareXy(const std::map<int64_t, Eigen::Isometry3d>& estimate,
                   const std::map<int64_t, Eigen::Isometry3d>& truth);

}  // namespace viwid::daemon::testing
