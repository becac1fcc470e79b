// The options `viwid import --nexmon-pcap` and `viwid nexmon` share: which
// cores and spatial streams were captured, and the CSI format.
#pragma once

#include <string>

#include "viwid/tool/args.h"
#include "viwid/tool/nexmon_assembler.h"

namespace viwid::tool {

// Adds <prefix>cores, <prefix>streams and <prefix>chip.
void AddNexmonOptions(ArgParser& p, const std::string& prefix);
// Reads them into *assembly (masks) and returns the chip; UsageError for a
// malformed mask or an unknown chip.
NexmonChip NexmonOptionsFrom(const ArgParser& p, const std::string& prefix,
                             NexmonAssemblyOptions* assembly);

}  // namespace viwid::tool
