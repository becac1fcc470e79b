// `viwid run`: a recording through the daemon's own Pipeline (reorder ->
// translate -> CSI frontend -> estimator), in process and without sockets.
// Every input passes the same checks as at the daemon's ingress and in the
// same order, so the poses are the ones the daemon would have published.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "viwid/tool/tum.h"
#include "viwid/v1/config.pb.h"
#include "viwid/v1/estimates.pb.h"
#include "viwid/v1/status.pb.h"

namespace viwid::tool {

struct OfflineRunResult {
  Trajectory online;  // one pose per accepted odometry message, as published
  Trajectory
      smoothed;  // each keyframe's last fixed-lag estimate (when it left the window, or at the end)
  v1::ApMap map;        // the final AP map
  uint64_t inputs = 0;  // input messages read
  uint64_t solves = 0;
  uint64_t bearings_gated = 0;  // refused by the estimator's gate
  double wall_s = 0.0;
  std::map<std::string, uint64_t> rejected;  // "<kind>/<reason>", as the daemon counts
  // Damage that ended the recording early ("" if it was read to its end);
  // everything above covers the messages before it, as replay would send.
  std::string recording_error;
  v1::TurnConsistency turn_consistency;  // the array self-check at the end
};

// Runs `recording` with `config` (the daemon's configuration). `map_file`, if
// not empty, is an AP map file (save_map format) loaded first, as the daemon
// loads its checkpoint. progress(done_bytes) is called now and then.
// on_pose, if set, sees every published pose as the daemon would send it
// (with its covariance and flags), in order; OfflineRunResult::online keeps
// only the poses.
// Throws std::runtime_error on an unusable config or map file, or a
// recording that cannot be opened; damage later in the recording ends the
// run early and is reported in recording_error.
OfflineRunResult RunOffline(const std::string& recording, const v1::DaemonConfig& config,
                            const std::string& map_file = "",
                            void (*progress)(uint64_t, void*) = nullptr,
                            void* progress_arg = nullptr,
                            const std::function<void(const v1::PoseEstimate&)>& on_pose = {});

}  // namespace viwid::tool
