// Where the marginalization prior's blocks live now. The prior names its
// blocks by key (a keyframe id, an AP index), not by address: keyframes leave
// the window and AP slots are reused. Every factor set that includes the
// prior — the problem, the next marginalization, an AP's removal or dormancy
// — resolves the keys here, the same way.
#pragma once

#include <vector>

#include "viwid/estimator/marginalization.h"
#include "viwid/estimator/window_state.h"

namespace viwid::est {

// The parameter block of a key in the window or the AP table; CHECKs that
// it exists (a prior over a pose outside the window is a bug).
BlockRef RefFor(const BlockKey& key, Window* window, std::vector<ApTrack>* aps);
// The prior's blocks in its key order. With first_estimate_jacobians each is
// linearized where the prior was (docs/estimator.md, Marginalization).
std::vector<BlockRef> PriorBlocks(Window* window, std::vector<ApTrack>* aps,
                                  bool first_estimate_jacobians);

}  // namespace viwid::est
