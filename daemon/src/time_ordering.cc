#include "viwid/daemon/time_ordering.h"

#include <algorithm>
#include <limits>

namespace viwid::daemon {

namespace {
// a + b without signed overflow (timestamps are untrusted int64).
int64_t SaturatingAdd(int64_t a, int64_t b) {
  if (b > 0 && a > std::numeric_limits<int64_t>::max() - b) {
    return std::numeric_limits<int64_t>::max();
  }
  if (b < 0 && a < std::numeric_limits<int64_t>::min() - b) {
    return std::numeric_limits<int64_t>::min();
  }
  return a + b;
}
}  // namespace

const char* ToString(Admission a) {
  switch (a) {
    case Admission::kAccepted: return "accepted";
    case Admission::kLate: return "late";
    case Admission::kFarFuture: return "far_future";
    case Admission::kNewEpoch: return "new_epoch";
  }
  return "unknown";
}

TimeOrdering::TimeOrdering(const TimeOrderingOptions& options) : options_(options) {
  options_.lateness_ns = std::max<int64_t>(0, options_.lateness_ns);
  options_.max_future_ns = std::max<int64_t>(0, options_.max_future_ns);
}

int64_t TimeOrdering::FutureLimit() const {
  if (!HasReference()) return std::numeric_limits<int64_t>::max();
  return SaturatingAdd(Reference(), options_.max_future_ns);
}

Admission TimeOrdering::AdmitOdometry(int64_t t_ns) {
  Admission verdict = Admission::kAccepted;
  if (HasReference() && t_ns > FutureLimit()) {
    verdict = Admission::kFarFuture;
  } else if (has_odom_ && t_ns <= newest_odom_) {
    verdict = Admission::kLate;
  }
  if (verdict != Admission::kAccepted) {
    if (NoteEpochCandidate(t_ns)) {
      Reset();
      ++epoch_changes_;
      has_odom_ = true;
      newest_odom_ = t_ns;
      return Admission::kNewEpoch;
    }
    return verdict;
  }
  candidates_ = 0;
  has_odom_ = true;
  newest_odom_ = t_ns;
  return Admission::kAccepted;
}

bool TimeOrdering::NoteEpochCandidate(int64_t t_ns) {
  // Only samples far from the current reference say anything about a new
  // epoch; a slightly late duplicate does not.
  const int64_t ref = Reference();
  const bool far = t_ns > FutureLimit() ||
                   t_ns < SaturatingAdd(ref, -options_.max_future_ns);
  if (!far) return false;
  const bool consistent = candidates_ > 0 && t_ns > last_candidate_ &&
                          t_ns <= SaturatingAdd(last_candidate_, options_.max_future_ns);
  candidates_ = consistent ? candidates_ + 1 : 1;
  last_candidate_ = t_ns;
  return options_.epoch_confirm_count > 0 && candidates_ >= options_.epoch_confirm_count;
}

Admission TimeOrdering::AdmitBuffered(int64_t t_ns) {
  if (HasReference() && t_ns > FutureLimit()) return Admission::kFarFuture;
  if (has_released_ && t_ns < last_released_) return Admission::kLate;
  int64_t threshold = 0;
  if (ReleaseThreshold(&threshold) && t_ns < threshold) {
    // Its release slot has passed: odometry up to threshold + lateness was
    // processed already.
    return Admission::kLate;
  }
  if (!has_any_ || t_ns > newest_any_) newest_any_ = t_ns;
  has_any_ = true;
  return Admission::kAccepted;
}

bool TimeOrdering::ReleaseThreshold(int64_t* t_ns) const {
  if (!has_odom_) return false;
  *t_ns = SaturatingAdd(newest_odom_, -options_.lateness_ns);
  return true;
}

void TimeOrdering::OnReleased(int64_t t_ns) {
  if (!has_released_ || t_ns > last_released_) last_released_ = t_ns;
  has_released_ = true;
}

void TimeOrdering::Reset() {
  has_odom_ = false;
  newest_odom_ = 0;
  has_any_ = false;
  newest_any_ = 0;
  has_released_ = false;
  last_released_ = 0;
  candidates_ = 0;
  last_candidate_ = 0;
}

}  // namespace viwid::daemon
