// The socket-free heart of the daemon: validated envelopes in, poses and
// bearings out. It owns the ordering policy (TimeOrdering + ReorderBuffer),
// the proto -> core translation, the CSI frontend and the estimator.
//
// Deterministic: the outputs are a function of the order of Process() calls
// only (no clock is read), so `viwid run` (in-process) and viwidd produce the
// same trajectory from the same recording. Not thread-safe; one owner thread.
//
// Per accepted odometry message exactly one PoseEstimate is produced, at
// once and BEFORE the estimator update that sample triggers: the odometry
// pose corrected with map <- odom as of the last solve (for every sample but
// a keyframe's that is exactly the estimator's own answer; a solve's
// correction applies from the next sample on). So a solve never delays the
// pose of the sample that triggered it. CSI and bearings wait in the
// reordering buffer until odometry has passed them by `lateness`.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "viwid/csi/frontend.h"
#include "viwid/daemon/counters.h"
#include "viwid/daemon/pipeline_options.h"
#include "viwid/daemon/reorder_buffer.h"
#include "viwid/daemon/time_ordering.h"
#include "viwid/estimator/estimator.h"
#include "viwid/estimator/turn_consistency.h"
#include "viwid/v1/envelope.pb.h"

namespace viwid::daemon {

struct PipelineOutput {
  std::vector<v1::PoseEstimate> poses;  // one per accepted odometry message
  std::vector<v1::Bearing> bearings;    // frontend bearings (if emit_bearings)
  bool solved = false;                  // the estimator ran a solve
  void Clear() {
    poses.clear();
    bearings.clear();
    solved = false;
  }
};

// The sensor time of an input envelope (0 when it has no input payload).
int64_t SensorTimeNs(const v1::Envelope& envelope);

class Pipeline {
 public:
  // Counts go to *counters (which must outlive the pipeline): rejections as
  // rejected "<type>/<reason>", everything else under other "<area>/<what>".
  static std::unique_ptr<Pipeline> Create(const PipelineOptions& options,
                                          DaemonCounters* counters, std::string* error);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // `envelope` must have passed io::ValidateEnvelope. Appends to *out; the
  // pose goes to the pose sink instead when one is set.
  void Process(v1::Envelope envelope, PipelineOutput* out);
  // Receives each pose as soon as it exists, before the estimator update
  // that follows it (the daemon publishes from here). Empty: out->poses.
  using PoseSink = std::function<void(v1::PoseEstimate)>;
  void set_pose_sink(PoseSink sink) { pose_sink_ = std::move(sink); }
  // End of stream: release everything still buffered, in order.
  void Flush(PipelineOutput* out);
  // Control "reset": forget the trajectory, the buffer and the ordering
  // history; keep_map keeps the APs as priors.
  void Reset(bool keep_map);

  std::vector<est::ApEstimate> ApMap() const;
  void LoadApMap(const std::vector<est::ApEstimate>& aps);
  est::EstimatorStats Stats() const;
  // The estimator's optimized keyframe poses in the window, oldest first
  // (`viwid run --smoothed-output` keeps each keyframe's last value).
  std::vector<std::pair<int64_t, Eigen::Isometry3d>> WindowPoses() const {
    return estimator_->WindowPoses();
  }

  size_t reorder_depth() const { return buffer_.size(); }
  // Newest odometry time, valid once has_sensor_time() (0 is a valid time).
  bool has_sensor_time() const { return ordering_.has_odometry(); }
  int64_t last_sensor_time_ns() const { return ordering_.newest_odometry_ns(); }
  uint64_t bearings_emitted() const { return bearings_emitted_; }
  // The turn self-check over every bearing (producers' and the frontend's)
  // and the accepted odometry; a warning is logged once when it finds the
  // array configuration wrong. The report is recomputed only when a new turn
  // came in (the daemon copies it into every status snapshot).
  est::TurnConsistencyReport TurnCheck() const {
    est::TurnConsistencyReport r = turn_report_;
    r.ambiguous_bearings_skipped = turn_check_.ambiguous_bearings_skipped();
    return r;
  }
  const PipelineOptions& options() const { return options_; }

 private:
  Pipeline(const PipelineOptions& options, DaemonCounters* counters);
  void ProcessOdometry(const v1::Envelope& env, PipelineOutput* out);
  void ProcessBuffered(v1::Envelope env, const char* kind, PipelineOutput* out);
  void Release(PipelineOutput* out);
  void Feed(const v1::Envelope& env, PipelineOutput* out);
  void FeedBearing(const v1::Bearing& msg);
  void FeedCsi(const v1::CsiPacket& msg, PipelineOutput* out);
  void AddFrontendBearing(const csi::Bearing& b, PipelineOutput* out);
  bool EnsureFrontend(int channel);
  void StartNewEpoch(int64_t t_ns, PipelineOutput* out);
  void CountEstimatorResult(est::InputResult r, bool from_csi);
  void CheckTurn(const est::BearingMeasurement& b);

  PipelineOptions options_;
  DaemonCounters* counters_;
  TimeOrdering ordering_;
  ReorderBuffer<v1::Envelope> buffer_;
  std::unique_ptr<est::Estimator> estimator_;
  std::optional<csi::Frontend> frontend_;  // built at the first CSI packet
  bool frontend_failed_ = false;           // geometry could not be built: CSI rejected
  uint64_t bearings_emitted_ = 0;
  est::TurnConsistency turn_check_;
  est::TurnConsistencyReport turn_report_;
  uint64_t turns_reported_ = 0;  // turn_check_.turns_seen() when turn_report_ was made
  bool turn_warning_logged_ = false;
  PoseSink pose_sink_;
  std::vector<std::pair<int64_t, v1::Envelope>> released_;  // scratch
};

}  // namespace viwid::daemon
