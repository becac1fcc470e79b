// `viwid import --bearings FILE.csv`: the bearings CSV parser.
#include <cstddef>
#include <cstdint>
#include <string>

#include "quiet_logs.h"
#include "viwid/tool/bearings_csv.h"
#include "viwid/tool/errors.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  viwid::fuzz::SilenceProtobufLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    viwid::tool::BearingsReadReport report;
    viwid::tool::ParseBearingsCsv(std::string(reinterpret_cast<const char*>(data), size),
                                  "fuzz.csv", &report);
  } catch (const viwid::tool::InputError&) {
  }
  return 0;
}
