// Room in a full AP table (options.max_aps): which entry gives way to a new
// AP identity. Only entries without a position (buffering) are candidates —
// an AP that was placed (active or dormant, from the window or a loaded map)
// is never dropped for one that was not. Among them the one heard least
// recently goes, by the arrival order of bearings (ApTrack::heard_seq): the
// sensor time is the sender's to choose, and a flood stamped ahead of the
// clock would look newer than a real AP. A flood of fresh identities (an
// attacker, or a building with more BSSIDs than the table holds) then cycles
// through the buffering slots, and an AP that keeps being heard keeps its
// slot as long as fewer new identities than there are buffering slots arrive
// between two of its bearings.
#pragma once

#include <vector>

namespace viwid::est {

struct ApTrack;  // window_state.h

// Index into aps of the entry to evict; −1 when no entry is buffering (the
// new AP is then refused: InputResult::kRejectedTooManyAps).
int PickApToEvict(const std::vector<ApTrack>& aps);

}  // namespace viwid::est
