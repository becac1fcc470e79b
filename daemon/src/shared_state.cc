#include "viwid/daemon/shared_state.h"

#include <sys/resource.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <algorithm>

#include "runtime.h"

namespace viwid::daemon {

void SolveTimer::Add(double ms, bool failed) {
  ++count_;
  if (failed) ++failures_;
  last_ms_ = ms;
  max_ms_ = std::max(max_ms_, ms);
  recent_.push_back(ms);
  if (recent_.size() > window_) recent_.pop_front();
}

v1::SolveTiming SolveTimer::Summary() const {
  v1::SolveTiming t;
  t.set_count(count_);
  t.set_failures(failures_);
  t.set_last_ms(last_ms_);
  t.set_max_ms(max_ms_);
  if (!recent_.empty()) {
    std::vector<double> v(recent_.begin(), recent_.end());
    std::sort(v.begin(), v.end());
    t.set_median_ms(v[v.size() / 2]);
    t.set_p99_ms(v[std::min(v.size() - 1, static_cast<size_t>(0.99 * v.size()))]);
  }
  return t;
}

void SharedState::SetEstimator(const EstimatorSnapshot& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  estimator_ = s;
}

EstimatorSnapshot SharedState::Estimator() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return estimator_;
}

void SharedState::SetMap(std::shared_ptr<const v1::ApMap> map) {
  std::lock_guard<std::mutex> lock(mutex_);
  map_ = std::move(map);
}

std::shared_ptr<const v1::ApMap> SharedState::Map() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return map_;
}

void SharedState::SetPersistence(const PersistenceHealth& p) {
  std::lock_guard<std::mutex> lock(mutex_);
  persistence_ = p;
}

PersistenceHealth SharedState::Persistence() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return persistence_;
}

void SharedState::Beat(Worker w) {
  beats_[static_cast<int>(w)].store(SteadyNowNs(), std::memory_order_relaxed);
}

bool SharedState::AllAlive(std::chrono::steady_clock::duration max_age) const {
  const int64_t now = SteadyNowNs();
  const int64_t limit = std::chrono::duration_cast<std::chrono::nanoseconds>(max_age).count();
  for (const auto& b : beats_) {
    if (now - b.load(std::memory_order_relaxed) > limit) return false;
  }
  return true;
}

int64_t PeakRssBytes() {
  struct rusage ru {};
  if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
  return static_cast<int64_t>(ru.ru_maxrss) * 1024;  // Linux reports kB
}

HeapUsage CurrentHeapUsage() {
  HeapUsage h;
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
  const struct mallinfo2 mi = mallinfo2();
  h.in_use = mi.uordblks + mi.hblkhd;
  h.held = mi.arena + mi.hblkhd;
#endif
  return h;
}

void TrimHeap() {
#ifdef __GLIBC__
  malloc_trim(0);
#endif
}

}  // namespace viwid::daemon
