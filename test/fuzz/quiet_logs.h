// Fuzz inputs trigger error logs by the thousand (protobuf's invalid UTF-8
// message for every bad string field, the daemon's glog lines); writing them
// would dominate the run time and bury a crash report. The fuzz targets
// silence them in LLVMFuzzerInitialize unless VIWID_FUZZ_LOGS is set (to see
// what a crashing input logs). Counted rejections are unaffected.
#pragma once

#include <google/protobuf/stubs/logging.h>

#include <cstdlib>

namespace viwid::fuzz {

inline bool LogsWanted() { return std::getenv("VIWID_FUZZ_LOGS") != nullptr; }

inline void SilenceProtobufLogs() {
  if (!LogsWanted()) google::protobuf::SetLogHandler(nullptr);
}

}  // namespace viwid::fuzz
