// What the estimator thread and the supervisor publish for the other threads:
// the latest estimator figures, the latest AP map, the persistence health, and
// per-thread heartbeats. Readers (control, publisher, checkpointing) never wait
// for the estimator: they copy the latest snapshot under a short lock.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "viwid/estimator/estimator.h"
#include "viwid/estimator/turn_consistency.h"
#include "viwid/v1/estimates.pb.h"
#include "viwid/v1/status.pb.h"

namespace viwid::daemon {

// Solve durations over a sliding window of the most recent solves.
class SolveTimer {
 public:
  explicit SolveTimer(size_t window = 1000) : window_(window) {}
  void Add(double ms, bool failed);
  v1::SolveTiming Summary() const;

 private:
  size_t window_;
  std::deque<double> recent_;
  uint64_t count_ = 0;
  uint64_t failures_ = 0;
  double last_ms_ = 0.0;
  double max_ms_ = 0.0;
};

struct EstimatorSnapshot {
  est::EstimatorStats stats;
  v1::SolveTiming timing;
  bool has_sensor_time = false;  // last_sensor_time_ns is valid (0 is a valid time)
  int64_t last_sensor_time_ns = 0;
  uint64_t bearings_emitted = 0;
  uint64_t reorder_depth = 0;
  est::TurnConsistencyReport turn_consistency;
};

struct PersistenceHealth {
  std::string state_dir;
  int64_t last_checkpoint_unix_ns = 0;
  std::string checkpoint_error;  // "" = healthy
};

enum class Worker { kIngest = 0, kEstimator, kPublisher, kControl, kCount };

class SharedState {
 public:
  void SetEstimator(const EstimatorSnapshot& s);
  EstimatorSnapshot Estimator() const;

  void SetMap(std::shared_ptr<const v1::ApMap> map);
  std::shared_ptr<const v1::ApMap> Map() const;

  void SetPersistence(const PersistenceHealth& p);
  PersistenceHealth Persistence() const;

  // Heartbeats: each worker beats once per loop iteration (steady clock).
  void Beat(Worker w);
  // True when every worker beat within `max_age`.
  bool AllAlive(std::chrono::steady_clock::duration max_age) const;

 private:
  mutable std::mutex mutex_;
  EstimatorSnapshot estimator_;
  std::shared_ptr<const v1::ApMap> map_ = std::make_shared<v1::ApMap>();
  PersistenceHealth persistence_;
  std::atomic<int64_t> beats_[static_cast<int>(Worker::kCount)] = {};
};

// Peak resident set size of this process, bytes (getrusage).
int64_t PeakRssBytes();

// The C heap (glibc mallinfo2): bytes in use by the program, and bytes the
// allocator holds (in use + free). Zero where unavailable.
struct HeapUsage {
  uint64_t in_use = 0;
  uint64_t held = 0;
};
HeapUsage CurrentHeapUsage();
// Gives free heap pages back to the system (glibc malloc_trim). With several
// threads allocating, glibc keeps a per-thread arena at its high-water mark;
// trimming now and then keeps the RSS near what is really in use.
void TrimHeap();

}  // namespace viwid::daemon
