#include "estimator_loop.h"

#include <glog/logging.h>

#include "viwid/daemon/translate.h"

namespace viwid::daemon {

namespace {

constexpr auto kPopTimeout = std::chrono::milliseconds(50);
// The shared snapshot is refreshed at most this often (it copies a few
// hundred bytes; readers see figures at most this old).
constexpr auto kSnapshotPeriod = std::chrono::milliseconds(50);

class EstimatorLoop {
 public:
  EstimatorLoop(Runtime* rt, std::unique_ptr<Pipeline> pipeline,
                const EstimatorLoopOptions& options)
      : rt_(rt),
        pipeline_(std::move(pipeline)),
        options_(options),
        map_period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(std::max(0.05, options.map_interval_s)))) {
    // Poses leave for the publisher the moment they exist, before the solve
    // their odometry may trigger.
    pipeline_->set_pose_sink([this](v1::PoseEstimate pose) {
      EgressItem e;
      e.kind = EgressItem::Kind::kPose;
      e.pose = std::move(pose);
      e.received_steady_ns = current_received_ns_;
      Push(std::move(e));
    });
  }

  void Run() {
    NameThisThread("viwid-estimator");
    auto next_map = std::chrono::steady_clock::now() + map_period_;
    auto next_snapshot = std::chrono::steady_clock::now();
    while (!rt_->stop_estimator.load()) {
      rt_->shared.Beat(Worker::kEstimator);
      if (auto item = rt_->ingest_queue.Pop(kPopTimeout)) Handle(std::move(*item));
      RunCommands();
      const auto now = std::chrono::steady_clock::now();
      if (now >= next_map) {
        PublishMap();
        next_map = now + map_period_;
      }
      if (now >= next_snapshot) {
        Snapshot();
        next_snapshot = now + kSnapshotPeriod;
      }
    }
    Drain();
  }

 private:
  void Handle(IngestItem item) {
    out_.Clear();
    current_received_ns_ = item.received_steady_ns;
    const auto t0 = std::chrono::steady_clock::now();
    pipeline_->Process(std::move(item.envelope), &out_);
    if (out_.solved) {
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const est::EstimatorStats s = pipeline_->Stats();
      timer_.Add(ms, s.solve_failures != last_failures_);
      last_failures_ = s.solve_failures;
    }
    Emit(item.received_steady_ns);
  }

  void Emit(int64_t received_ns) {
    for (auto& p : out_.poses) {
      EgressItem e;
      e.kind = EgressItem::Kind::kPose;
      e.pose = std::move(p);
      e.received_steady_ns = received_ns;
      Push(std::move(e));
    }
    for (auto& b : out_.bearings) {
      EgressItem e;
      e.kind = EgressItem::Kind::kBearing;
      e.bearing = std::move(b);
      // Bearings are debugging output: they do not wake the publisher (most
      // already rode along with a pose; measured ~112-122 -> ~101 publisher
      // wake-ups/s) but leave with the next pose, in order, or at the
      // publisher's 50 ms timeout. As low-priority items they get 3/4 of the
      // egress queue, so under a flood bearings are shed (counted under
      // egress_queue) before poses.
      Push(std::move(e), /*low_priority=*/true);
    }
  }

  void Push(EgressItem e, bool low_priority = false) {
    if (!rt_->egress_queue.TryPush(std::move(e), 0, low_priority)) {
      rt_->counters.dropped.Add("egress_queue");
    }
  }

  std::shared_ptr<const v1::ApMap> TakeMap() {
    const auto t0 = std::chrono::steady_clock::now();
    auto map = std::make_shared<v1::ApMap>();
    ToProto(pipeline_->ApMap(), pipeline_->last_sensor_time_ns(), map.get());
    rt_->shared.SetMap(map);
    // The AP map (with covariances) is computed on this thread; its cost
    // delays the poses queued behind it, so it is worth watching.
    const auto us = static_cast<uint64_t>(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    rt_->counters.other.Set("estimator/map_snapshot_us_last", us);
    max_map_us_ = std::max(max_map_us_, us);
    rt_->counters.other.Set("estimator/map_snapshot_us_max", max_map_us_);
    return map;
  }

  void PublishMap() {
    EgressItem e;
    e.kind = EgressItem::Kind::kMap;
    e.map = TakeMap();
    Push(std::move(e));
  }

  void Snapshot() {
    EstimatorSnapshot s;
    s.stats = pipeline_->Stats();
    s.timing = timer_.Summary();
    s.has_sensor_time = pipeline_->has_sensor_time();
    s.last_sensor_time_ns = pipeline_->last_sensor_time_ns();
    s.bearings_emitted = pipeline_->bearings_emitted();
    s.reorder_depth = pipeline_->reorder_depth();
    s.turn_consistency = pipeline_->TurnCheck();
    rt_->shared.SetEstimator(s);
  }

  void RunCommands() {
    while (auto cmd = rt_->commands.TryPop()) {
      Command& c = **cmd;
      if (!c.Begin()) continue;  // the control thread gave up on it
      switch (c.kind()) {
        case Command::Kind::kSnapshotMap:
          c.Finish(TakeMap(), "");
          break;
        case Command::Kind::kLoadMap:
          pipeline_->LoadApMap(c.aps);
          LOG(INFO) << "control: loaded an AP map of " << c.aps.size() << " APs";
          c.Finish(TakeMap(), "");
          break;
        case Command::Kind::kReset:
          pipeline_->Reset(c.keep_map);
          LOG(INFO) << "control: estimator reset (keep_map=" << c.keep_map << ")";
          c.Finish(TakeMap(), "");
          break;
      }
      Snapshot();
    }
  }

  // Shutdown: whatever is still queued gets processed within the budget (the
  // rest is counted as dropped), then the buffer is flushed into the
  // estimator and the final map is taken for the last checkpoint.
  void Drain() {
    const auto deadline = std::chrono::steady_clock::now() + options_.drain_budget;
    while (std::chrono::steady_clock::now() < deadline) {
      auto item = rt_->ingest_queue.TryPop();
      if (!item) break;
      Handle(std::move(*item));
    }
    size_t left = 0;
    while (rt_->ingest_queue.TryPop()) ++left;
    if (left > 0) {
      rt_->counters.dropped.Add("shutdown_undrained", left);
      LOG(WARNING) << "shutdown: " << left << " queued inputs not processed (drain budget)";
    }
    out_.Clear();
    current_received_ns_ = 0;
    pipeline_->Flush(&out_);
    Emit(0);
    RunCommands();
    PublishMap();
    Snapshot();
    rt_->estimator_done.store(true);
  }

  Runtime* rt_;
  std::unique_ptr<Pipeline> pipeline_;
  const EstimatorLoopOptions options_;
  const std::chrono::steady_clock::duration map_period_;
  PipelineOutput out_;
  SolveTimer timer_;
  uint64_t last_failures_ = 0;
  uint64_t max_map_us_ = 0;
  int64_t current_received_ns_ = 0;  // arrival of the input being processed
};

}  // namespace

void RunEstimator(Runtime* rt, std::unique_ptr<Pipeline> pipeline,
                  const EstimatorLoopOptions& options) {
  EstimatorLoop loop(rt, std::move(pipeline), options);
  loop.Run();
}

}  // namespace viwid::daemon
