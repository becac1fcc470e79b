// Where an AP's bearings entered the marginalization prior lately, so that
// repeated bearings from one place count once-ish (DESIGN §6: WiFi bearing
// errors are correlated over seconds and metres — an NLOS stretch seen from
// a standing robot gives tens of bearings with the same bias).
//
// A bearing marginalized within `radius_m` of k earlier ones of the same AP
// (within the last `memory_s`) enters with σ·√(1 + k): the information that
// one place contributes grows like log(n) instead of n. The default radius
// is below the keyframes' distance spacing (0.3 m), so a robot that drives
// on is not affected; one that stands, creeps or turns in place is. Without
// it a robot standing 40 s where an AP's bearings were 12° off wrote 80 such
// bearings into the prior as independent (val_office_vio, 600–640 s, where
// the run's error peaks: 1.51 m, 1.22 m with it; docs/estimator.md,
// "Repeated places in the prior").
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>

namespace viwid::est {

struct PriorPlaceOptions {
  double radius_m = 0.25;  // ≤ 0: off (every bearing at its own σ)
  double memory_s = 30.0;
  int max_entries = 256;  // bounds memory when keyframes come faster than usual
};

class PriorPlaceHistory {
 public:
  // The σ multiplier √(1 + k) for a bearing taken at `place` (world XY of the
  // array) at `t_ns`, k the recorded places within the radius and the memory;
  // then records this one. Times are expected in order; an older time than
  // the newest recorded one forgets nothing.
  double InflationAndRecord(const Eigen::Vector2d& place, int64_t t_ns,
                            const PriorPlaceOptions& options);
  size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    Eigen::Vector2d place;
    int64_t t_ns;
  };
  std::deque<Entry> entries_;
};

}  // namespace viwid::est
