// Internal to viwid_daemon: what the daemon's threads share (queues, counters,
// snapshots, stop flags) and the items that travel between them. Each ZeroMQ
// socket is owned by exactly one thread and never appears here.
#pragma once

#include <pthread.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "viwid/daemon/bounded_queue.h"
#include "viwid/daemon/counters.h"
#include "viwid/daemon/shared_state.h"
#include "viwid/estimator/types.h"
#include "viwid/v1/config.pb.h"
#include "viwid/v1/envelope.pb.h"
#include "viwid/v1/estimates.pb.h"

namespace viwid::daemon {

inline int64_t SteadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Names the calling thread (at most 15 characters) so top -H, perf and
// /proc/<pid>/task tell the daemon's threads apart.
inline void NameThisThread(const char* name) { pthread_setname_np(pthread_self(), name); }

// ingest -> estimator: a validated envelope and when it arrived.
struct IngestItem {
  v1::Envelope envelope;
  int64_t received_steady_ns = 0;
};

// estimator -> publisher.
struct EgressItem {
  enum class Kind { kPose, kBearing, kMap };
  Kind kind = Kind::kPose;
  v1::PoseEstimate pose;                  // kPose (map_to_odom is derived from it)
  v1::Bearing bearing;                    // kBearing
  std::shared_ptr<const v1::ApMap> map;   // kMap
  int64_t received_steady_ns = 0;         // kPose: arrival of its odometry
};

// control -> estimator: work that must run on the estimator's thread, with a
// bounded wait on the control side. If the control thread gives up before the
// estimator started the command, it is cancelled and never runs.
class Command {
 public:
  enum class Kind { kSnapshotMap, kLoadMap, kReset };
  Command(Kind kind) : kind_(kind) {}

  Kind kind() const { return kind_; }
  std::vector<est::ApEstimate> aps;  // kLoadMap
  bool keep_map = false;             // kReset

  // Estimator side: false when cancelled (then skip it).
  bool Begin();
  void Finish(std::shared_ptr<const v1::ApMap> map, std::string error);
  // Control side: true when finished within `timeout`; otherwise false and
  // *why says whether it was cancelled (never runs) or is still running.
  bool Wait(std::chrono::milliseconds timeout, std::string* why);

  std::shared_ptr<const v1::ApMap> result_map() const;
  std::string result_error() const;

 private:
  enum class Phase { kPending, kRunning, kDone, kCancelled };
  const Kind kind_;
  mutable std::mutex mutex_;
  std::condition_variable done_;
  Phase phase_ = Phase::kPending;
  std::shared_ptr<const v1::ApMap> map_;
  std::string error_;
};

struct Runtime {
  Runtime(const v1::DaemonConfig& c, size_t queue_capacity, size_t ingest_max_bytes,
          double reject_log_interval_s)
      : config(c),
        reject_log(reject_log_interval_s),
        ingest_queue(queue_capacity, ingest_max_bytes),
        egress_queue(queue_capacity),
        commands(64) {}

  const v1::DaemonConfig config;
  const std::chrono::steady_clock::time_point start_time = std::chrono::steady_clock::now();
  DaemonCounters counters;
  RejectLog reject_log;
  SharedState shared;
  BoundedQueue<IngestItem> ingest_queue;
  BoundedQueue<EgressItem> egress_queue;
  BoundedQueue<std::shared_ptr<Command>> commands;

  // Shutdown happens in stages (ingest first, then the estimator drains, then
  // the publisher and control), so each thread has its own flag.
  std::atomic<bool> stop_ingest{false};
  std::atomic<bool> stop_estimator{false};
  std::atomic<bool> stop_publisher{false};
  std::atomic<bool> stop_control{false};
  std::atomic<bool> estimator_done{false};  // final map snapshot taken

  // Set before the threads start when the input socket is a CURVE server:
  // its one socket monitor (libzmq allows one per socket) is the ingest
  // thread's, which then also counts the auth/* handshake failures.
  std::string curve_input_endpoint;
};

}  // namespace viwid::daemon
