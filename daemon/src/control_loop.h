// Internal: the control thread. Owns the REP socket and answers every request
// within a bounded time: status and get_map from the latest snapshots without
// waiting for the estimator; save_map, load_map and reset go to the estimator
// thread as commands with a bounded wait (an error reply on timeout).
#pragma once

#include <zmq.hpp>

#include "runtime.h"
#include "viwid/daemon/checkpointer.h"
#include "viwid/daemon/map_path.h"

namespace viwid::daemon {

struct ControlOptions {
  std::chrono::milliseconds command_timeout{800};
  size_t max_request_bytes = 64 * 1024;
  size_t max_aps = 256;
  MapPathRules map_paths;  // save_map / load_map (map_path.h)
};

void RunControl(Runtime* rt, zmq::socket_t socket, const ControlOptions& options);

}  // namespace viwid::daemon
