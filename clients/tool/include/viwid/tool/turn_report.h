// The array self-check (Status.turn_consistency) as text, for `viwid status`
// and the summary of `viwid run`.
#pragma once

#include <string>

#include "viwid/v1/status.pb.h"

namespace viwid::tool {

// "array self-check: consistent over 42 turns (bearing/yaw ratio 0.98); per AP: a consistent
// (12), ..." plus, for a bad verdict, a line with the likely cause. Ends with "\n".
std::string FormatTurnConsistency(const v1::TurnConsistency& t);

}  // namespace viwid::tool
