// A one-line progress bar with rate and ETA, drawn only when the stream is a
// terminal (redirected output gets a final summary line instead).
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace viwid::tool {

class ProgressBar {
 public:
  // `total` in the same unit as Update's `done` (e.g. bytes of the file);
  // `unit` names the rate's count (e.g. "msg").
  ProgressBar(FILE* out, uint64_t total, std::string unit);

  // Redraws at most ~10 times per second. `count` is what the rate counts.
  void Update(uint64_t done, uint64_t count);
  // Clears the bar (terminal) so a summary can follow.
  void Finish();

  bool enabled() const { return enabled_; }
  // "1:02:03" / "2:03" for seconds.
  static std::string FormatDuration(double seconds);

 private:
  FILE* out_;
  uint64_t total_;
  std::string unit_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace viwid::tool
