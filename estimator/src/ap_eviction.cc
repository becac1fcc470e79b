// The AP table's eviction (ap_eviction.h): the policy, and the AP life
// cycle's removal of everything in the window that refers to an evicted
// entry's slot (the Smoother drops its pending bearings for the slot).
#include "viwid/estimator/ap_eviction.h"

#include <algorithm>

#include "viwid/estimator/ap_life_cycle.h"

namespace viwid::est {

int PickApToEvict(const std::vector<ApTrack>& aps) {
  int victim = -1;
  for (size_t i = 0; i < aps.size(); ++i) {
    if (aps[i].state != ApState::kBuffering) continue;
    if (victim < 0 || aps[i].heard_seq < aps[victim].heard_seq) victim = static_cast<int>(i);
  }
  return victim;
}

void ApLifeCycle::Evict(int index, Window* window) {
  ApTrack& ap = aps_[index];
  // A buffering AP has no block in the problem; one demoted to buffering
  // whose removal from the prior failed then would still have one.
  RemoveFromPrior(ap, window);
  // The slot is reused by the next AP: none of the evicted one's bearings
  // may stay attached to it.
  for (Keyframe& kf : window->keyframes) {
    const size_t before = kf.bearings.size();
    kf.bearings.erase(std::remove_if(kf.bearings.begin(), kf.bearings.end(),
                                     [&](const RawBearing& b) { return b.ap == index; }),
                      kf.bearings.end());
    if (kf.bearings.size() != before) kf.representatives_valid = false;
  }
  ap_index_.erase(ap.id);
  ap = ApTrack();
  ap.index = index;
  ++evicted_;
}

}  // namespace viwid::est
