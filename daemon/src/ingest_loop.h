// Internal: the ingest thread. Owns the PULL socket; receives, size-checks,
// parses, validates and counts every message, and hands accepted envelopes to
// the estimator through the bounded ingest queue (full: drop and count).
#pragma once

#include <zmq.hpp>

#include "runtime.h"

namespace viwid::daemon {

void RunIngest(Runtime* rt, zmq::socket_t socket);

}  // namespace viwid::daemon
