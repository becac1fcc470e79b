// quiet_logs.h for targets that run daemon code, which logs through glog.
#pragma once

#include <glog/logging.h>

#include "quiet_logs.h"

namespace viwid::fuzz {

inline void SilenceLogs() {
  SilenceProtobufLogs();
  if (!LogsWanted()) FLAGS_minloglevel = google::GLOG_FATAL;
}

}  // namespace viwid::fuzz
