#include "viwid/tool/offline_run.h"

#include <chrono>
#include <stdexcept>

#include "viwid/daemon/checkpointer.h"
#include "viwid/daemon/counters.h"
#include "viwid/daemon/pipeline.h"
#include "viwid/daemon/pipeline_options.h"
#include "viwid/daemon/translate.h"
#include "viwid/io/map_file.h"
#include "viwid/io/recording.h"
#include "viwid/io/validate.h"
#include "viwid/tool/convert.h"

namespace viwid::tool {
namespace {

// Keeps each keyframe's newest estimate; a keyframe's last update is the one
// it had when it left the window.
void AbsorbWindow(const std::vector<std::pair<int64_t, Eigen::Isometry3d>>& window,
                  std::map<int64_t, Eigen::Isometry3d>* latest) {
  for (const auto& [t, pose] : window) (*latest)[t] = pose;
}

}  // namespace

OfflineRunResult RunOffline(const std::string& recording, const v1::DaemonConfig& config,
                            const std::string& map_file, void (*progress)(uint64_t, void*),
                            void* progress_arg,
                            const std::function<void(const v1::PoseEstimate&)>& on_pose) {
  daemon::PipelineOptions options;
  std::string error;
  if (!daemon::MakePipelineOptions(config, &options, &error)) {
    throw std::runtime_error("configuration: " + error);
  }
  daemon::DaemonCounters counters;
  std::unique_ptr<daemon::Pipeline> pipeline = daemon::Pipeline::Create(options, &counters, &error);
  if (!pipeline) throw std::runtime_error(error);
  if (!map_file.empty()) {
    // The daemon's loader: the same checks, and APs without a position
    // (still buffering when the file was saved) are left out.
    std::vector<est::ApEstimate> aps;
    if (!daemon::Checkpointer::Load(map_file, config.estimator().max_aps(), &aps, &error)) {
      throw std::runtime_error(error);
    }
    pipeline->LoadApMap(aps);
  }

  io::RecordingReader reader;
  if (!reader.Open(recording)) throw std::runtime_error(reader.error().message);
  OfflineRunResult r;
  std::map<int64_t, Eigen::Isometry3d> smoothed;
  daemon::PipelineOutput out;
  const size_t max_bytes = config.limits().max_message_bytes();
  const auto wall0 = std::chrono::steady_clock::now();
  auto take = [&](const daemon::PipelineOutput& o) {
    for (const v1::PoseEstimate& p : o.poses) {
      r.online.push_back({p.timestamp_ns(), FromProto(p.pose())});
      if (on_pose) on_pose(p);
    }
    if (o.solved) AbsorbWindow(pipeline->WindowPoses(), &smoothed);
  };
  v1::Envelope e;
  while (reader.Next(&e)) {
    if (!e.has_csi() && !e.has_bearing() && !e.has_odometry()) continue;  // recorded outputs
    ++r.inputs;
    // The daemon's ingress, in the same order: size limit, then validation.
    const char* kind = io::PayloadKind(e);
    if (e.ByteSizeLong() > max_bytes) {
      counters.rejected.Add(std::string(kind) + "/" + io::ToString(io::Reason::kTooLarge));
      continue;
    }
    const io::Validation v = io::ValidateEnvelope(e);
    if (!v.ok()) {
      counters.rejected.Add(std::string(kind) + "/" + io::ToString(v.reason));
      continue;
    }
    counters.received.Add(kind);
    out.Clear();
    pipeline->Process(std::move(e), &out);
    take(out);
    if (progress && (r.inputs & 1023) == 0) progress(reader.offset(), progress_arg);
  }
  // Like replay: the messages before damage still count (and are flushed).
  if (!reader.error().ok()) r.recording_error = reader.error().message;
  out.Clear();
  pipeline->Flush(&out);
  take(out);
  AbsorbWindow(pipeline->WindowPoses(), &smoothed);
  for (const auto& [t, pose] : smoothed) r.smoothed.push_back({t, pose});
  daemon::ToProto(pipeline->ApMap(), pipeline->last_sensor_time_ns(), &r.map);
  r.solves = pipeline->Stats().solves;
  r.bearings_gated = pipeline->Stats().bearings_gated;
  r.rejected = counters.rejected.Snapshot();
  daemon::ToProto(pipeline->TurnCheck(), &r.turn_consistency);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace viwid::tool
