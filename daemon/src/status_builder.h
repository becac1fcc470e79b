// Internal: assembles viwid.v1.Status from counters, queue depths and the
// latest snapshots; never waits for the estimator thread.
#pragma once

#include "runtime.h"
#include "viwid/v1/status.pb.h"

namespace viwid::daemon {

v1::Status BuildStatus(const Runtime& rt);

// One line for logs and sd_notify STATUS=.
std::string StatusLine(const v1::Status& s);

}  // namespace viwid::daemon
