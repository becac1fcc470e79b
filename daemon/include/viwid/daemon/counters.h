// Named event counters shared between the daemon's threads, and a rate-limited
// logger for rejected input.
//
// Counter names come from the code (a fixed set of "<type>/<reason>" strings),
// never from input bytes; the number of distinct names is still bounded so a
// bug cannot grow memory without limit (the excess lands in "other/overflow").
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

namespace viwid::daemon {

class Counters {
 public:
  explicit Counters(size_t max_names = 512) : max_names_(max_names) {}
  Counters(const Counters&) = delete;
  Counters& operator=(const Counters&) = delete;

  void Add(const std::string& name, uint64_t n = 1);
  // Overwrites (for gauges such as "persistence/loaded_aps").
  void Set(const std::string& name, uint64_t value);
  uint64_t Get(const std::string& name) const;
  std::map<std::string, uint64_t> Snapshot() const;
  void Clear();

 private:
  const size_t max_names_;
  mutable std::mutex mutex_;
  std::map<std::string, uint64_t> values_;
};

// The daemon's counter families; they map 1:1 onto viwid.v1.Status.
struct DaemonCounters {
  Counters received;  // accepted by validation, per input type
  Counters rejected;  // per "<type>/<reason>"
  Counters dropped;   // per queue or peer
  Counters other;     // frontend, estimator, persistence, pipeline
};

// Logs at most one line per reason per interval, with the number of
// occurrences suppressed since the last line. Wall-clock based, but it only
// decides what is logged, never what is computed.
class RejectLog {
 public:
  explicit RejectLog(double interval_s) : interval_(std::chrono::duration<double>(interval_s)) {}
  // Returns true when a line was written.
  bool Log(const std::string& reason, const std::string& detail);

 private:
  struct Entry {
    std::chrono::steady_clock::time_point last{};
    uint64_t suppressed = 0;
    bool logged_once = false;
  };
  const std::chrono::duration<double> interval_;
  std::mutex mutex_;
  std::map<std::string, Entry> entries_;
};

}  // namespace viwid::daemon
