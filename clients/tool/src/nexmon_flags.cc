#include "viwid/tool/nexmon_flags.h"

namespace viwid::tool {

void AddNexmonOptions(ArgParser& p, const std::string& prefix) {
  p.AddOption(prefix + "cores", "MASK",
              "cores captured, as given to makecsiparams -C; the i-th core of the mask is "
              "antenna i of the array",
              "0xf");
  p.AddOption(prefix + "streams", "MASK", "spatial streams captured (makecsiparams -N)", "0x1");
  p.AddOption(prefix + "chip", "CHIP",
              "CSI format: auto (each frame's chip field), 4339 or 43455c0 (int16), 4358 or "
              "4366c0 (packed float)",
              "auto");
}

NexmonChip NexmonOptionsFrom(const ArgParser& p, const std::string& prefix,
                             NexmonAssemblyOptions* assembly) {
  if (!ParseNexmonMask(p.Get(prefix + "cores"), &assembly->core_mask)) {
    throw UsageError("--" + prefix + "cores must be a mask 1..0xff (e.g. 0xf for cores 0..3)");
  }
  if (!ParseNexmonMask(p.Get(prefix + "streams"), &assembly->stream_mask)) {
    throw UsageError("--" + prefix + "streams must be a mask 1..0xff (e.g. 0x1)");
  }
  NexmonChip chip = NexmonChip::kAuto;
  if (!ParseNexmonChip(p.Get(prefix + "chip"), &chip)) {
    throw UsageError("--" + prefix + "chip must be auto, 4339, 43455c0, 4358 or 4366c0");
  }
  return chip;
}

}  // namespace viwid::tool
