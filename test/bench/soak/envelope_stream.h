// The soak's input: a simulated run's sensor messages in time order, made one
// at a time so that hours of raw CSI never sit in memory.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "sim_feed.h"
#include "viwid/sim/scenario.h"
#include "viwid/v1/envelope.pb.h"

namespace viwid::daemon::testing {

// The run's sensor messages in time order, made one at a time: odometry,
// and bearings or CSI packets (per AP at the given rate, ±30% jitter).
class EnvelopeStream {
 public:
  EnvelopeStream(const sim::SimulatedRun& run, bool csi, double csi_rate, uint64_t seed);

  // The next message; false at the end. *odometry_index is the index into
  // run.odometry when the message is odometry, else SIZE_MAX.
  bool Next(v1::Envelope* e, size_t* odometry_index);

 private:
  double Jitter() { return std::uniform_real_distribution<double>(0.7, 1.3)(rng_); }

  const sim::SimulatedRun& run_;
  size_t odo_ = 0, bearing_ = 0;
  std::unique_ptr<CsiSynthesizer> csi_;
  double period_ns_ = 0;
  std::vector<double> next_csi_;
  std::mt19937_64 rng_{12345};
};

}  // namespace viwid::daemon::testing
