#include "viwid/tool/turn_report.h"

#include <cstdio>

namespace viwid::tool {

std::string FormatTurnConsistency(const v1::TurnConsistency& t) {
  const v1::TurnConsistencyFigures& o = t.overall();
  char buf[160];
  std::snprintf(buf, sizeof buf, "array self-check: %s over %u turns (bearing change / -yaw change: %.2f)",
                o.verdict().empty() ? "not_enough_turns" : o.verdict().c_str(), o.turns(),
                o.median_ratio());
  std::string out = buf;
  if (t.aps_size() > 0) {
    out += "; per AP:";
    for (const v1::TurnConsistencyFigures& a : t.aps()) {
      std::snprintf(buf, sizeof buf, " %s %s (%u, %.2f)", a.ap_id().c_str(), a.verdict().c_str(),
                    a.turns(), a.median_ratio());
      out += buf;
    }
  }
  if (t.ambiguous_bearings_skipped() > 0) {
    out += "; " + std::to_string(t.ambiguous_bearings_skipped()) +
           " front/back ambiguous bearings not checked";
  }
  out += "\n";
  if (!t.likely_cause().empty()) out += "  likely cause: " + t.likely_cause() + "\n";
  return out;
}

}  // namespace viwid::tool
