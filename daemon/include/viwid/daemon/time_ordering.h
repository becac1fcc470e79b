// The sensor-time ordering policy of the pipeline (docs/daemon.md, "Ordering").
//
// Odometry is processed at once (poses are published at the odometry rate);
// an odometry sample not newer than the newest processed one is late. CSI and
// bearings wait in a reordering buffer until the newest ODOMETRY time minus
// `lateness` has passed them, then they are released in sensor-time order;
// one older than what was already released is late. Anything further than
// `max_future` ahead of the reference time (the newest odometry, or before any
// odometry the newest accepted message) is rejected as far-future.
//
// A genuine clock jump (a new epoch) shows up as a run of odometry that is all
// rejected (far-future or far in the past) but consistent with itself
// (increasing, steps within max_future). After `epoch_confirm_count` such
// samples with no accepted odometry in between, the new epoch is accepted: the
// caller flushes, resets its cores and carries on at the new time.
//
// Everything here is a pure function of the order of calls: no wall clock.
#pragma once

#include <cstdint>

namespace viwid::daemon {

struct TimeOrderingOptions {
  int64_t lateness_ns = 100'000'000;      // LimitsConfig.reorder_lateness_s
  int64_t max_future_ns = 10'000'000'000; // LimitsConfig.max_future_s
  uint32_t epoch_confirm_count = 20;      // consistent rejected odometry before a new epoch
};

enum class Admission {
  kAccepted,
  kLate,       // older than what was already processed / released
  kFarFuture,  // beyond the reference time + max_future
  kNewEpoch,   // accepted, and it starts a new epoch: flush and reset first
};
const char* ToString(Admission a);

class TimeOrdering {
 public:
  explicit TimeOrdering(const TimeOrderingOptions& options);

  Admission AdmitOdometry(int64_t t_ns);
  // For buffered kinds (CSI, bearings): admission only; the buffer holds them.
  Admission AdmitBuffered(int64_t t_ns);

  // Buffered items at or before this time may be released; false when no
  // odometry has been seen yet (nothing is released by time then).
  bool ReleaseThreshold(int64_t* t_ns) const;
  // Items after this time are far-future against the current reference.
  int64_t FutureLimit() const;
  // The caller released an item of time t_ns (also when forced by capacity).
  void OnReleased(int64_t t_ns);

  // Forget all history (control "reset", or after a new epoch was accepted).
  void Reset();

  bool has_odometry() const { return has_odom_; }
  int64_t newest_odometry_ns() const { return newest_odom_; }
  uint64_t epoch_changes() const { return epoch_changes_; }

 private:
  bool HasReference() const { return has_odom_ || has_any_; }
  int64_t Reference() const { return has_odom_ ? newest_odom_ : newest_any_; }
  // Tracks a rejected odometry sample; true when it confirms a new epoch.
  bool NoteEpochCandidate(int64_t t_ns);

  TimeOrderingOptions options_;
  bool has_odom_ = false;
  int64_t newest_odom_ = 0;
  bool has_any_ = false;
  int64_t newest_any_ = 0;  // newest accepted buffered time (reference before odometry)
  bool has_released_ = false;
  int64_t last_released_ = 0;
  uint32_t candidates_ = 0;
  int64_t last_candidate_ = 0;
  uint64_t epoch_changes_ = 0;
};

}  // namespace viwid::daemon
