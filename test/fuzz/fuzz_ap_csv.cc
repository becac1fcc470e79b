// `viwid eval --aps-truth FILE.csv`: the AP positions CSV parser.
#include <cstddef>
#include <cstdint>
#include <string>

#include "quiet_logs.h"
#include "viwid/tool/ap_map_io.h"
#include "viwid/tool/errors.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  viwid::fuzz::SilenceProtobufLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    viwid::tool::ParseApCsv(std::string(reinterpret_cast<const char*>(data), size), "fuzz.csv");
  } catch (const viwid::tool::InputError&) {
  }
  return 0;
}
