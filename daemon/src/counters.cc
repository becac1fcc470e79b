#include "viwid/daemon/counters.h"

#include <glog/logging.h>

namespace viwid::daemon {

namespace {
constexpr const char* kOverflowName = "other/overflow";
}  // namespace

void Counters::Add(const std::string& name, uint64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = values_.find(name);
  if (it != values_.end()) {
    it->second += n;
  } else if (values_.size() < max_names_) {
    values_.emplace(name, n);
  } else {
    values_[kOverflowName] += n;
  }
}

void Counters::Set(const std::string& name, uint64_t value) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = values_.find(name);
  if (it != values_.end()) {
    it->second = value;
  } else if (values_.size() < max_names_) {
    values_.emplace(name, value);
  }
}

uint64_t Counters::Get(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = values_.find(name);
  return it == values_.end() ? 0 : it->second;
}

std::map<std::string, uint64_t> Counters::Snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return values_;
}

void Counters::Clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  values_.clear();
}

bool RejectLog::Log(const std::string& reason, const std::string& detail) {
  const auto now = std::chrono::steady_clock::now();
  uint64_t suppressed = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // Reasons are code constants; cap anyway so the map stays small.
    if (entries_.size() >= 512 && entries_.count(reason) == 0) return false;
    Entry& e = entries_[reason];
    if (e.logged_once && now - e.last < interval_) {
      ++e.suppressed;
      return false;
    }
    suppressed = e.suppressed;
    e.suppressed = 0;
    e.last = now;
    e.logged_once = true;
  }
  if (suppressed > 0) {
    LOG(WARNING) << "rejected " << reason << ": " << detail << " (" << suppressed
                 << " more since the last report)";
  } else {
    LOG(WARNING) << "rejected " << reason << ": " << detail;
  }
  return true;
}

}  // namespace viwid::daemon
