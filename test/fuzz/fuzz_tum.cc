// `viwid import --odometry FILE.tum` and `viwid eval`: the TUM trajectory parser.
#include <cstddef>
#include <cstdint>
#include <string>

#include "quiet_logs.h"
#include "viwid/tool/errors.h"
#include "viwid/tool/tum.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  viwid::fuzz::SilenceProtobufLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    viwid::tool::TumReadReport report;
    viwid::tool::ParseTum(std::string(reinterpret_cast<const char*>(data), size), "fuzz.tum",
                          &report);
  } catch (const viwid::tool::InputError&) {
    // The documented outcome for a malformed file.
  }
  return 0;
}
