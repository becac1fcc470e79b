// An injected biased stretch (issue 16, "recovery"): every bearing of one AP
// in [start_s, start_s + length_s) from the run's first odometry time is
// offset by `offset_rad` and its RSSI raised to at least `rssi_dbm`, so that
// it looks like good data. Shared by Recovery.* and both benches' --inject
// (viwid_bench_validation edits envelopes, the trace bench and the tests a
// simulated run).
#pragma once

#include <cstdint>
#include <string>

#include "viwid/sim/scenario.h"

namespace viwid::est::testing {

struct BiasedStretch {
  std::string ap_id;
  double start_s = 0.0;
  double length_s = 0.0;
  double offset_rad = 0.0;
  double rssi_dbm = -45.0;

  // "AP:START_S:LEN_S:OFFSET_DEG". The AP id may hold colons itself (the
  // simulator's APs are MAC addresses): the numbers are the last three
  // fields. Throws std::runtime_error on anything else.
  static BiasedStretch Parse(const std::string& text);
  double end_s() const { return start_s + length_s; }
  // Edits one bearing (azimuth wrapped to (−π, π], RSSI raised) when it is
  // the stretch's AP inside the stretch (`t0_ns`: the run's first odometry
  // time); returns whether it did.
  bool Apply(const std::string& ap_id, int64_t t_ns, int64_t t0_ns, double* azimuth_rad,
             double* rssi_dbm) const;
};

// Applies the stretch to a simulated run's bearings (marking them
// in_bad_stretch); returns the number changed.
int InjectBiasedStretch(sim::SimulatedRun* run, const BiasedStretch& stretch);

}  // namespace viwid::est::testing
