#include "viwid/tool/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace viwid::tool {

ProgressBar::ProgressBar(FILE* out, uint64_t total, std::string unit)
    : out_(out),
      total_(total),
      unit_(std::move(unit)),
      enabled_(isatty(fileno(out)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

std::string ProgressBar::FormatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600) {
    std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%ld:%02ld", t / 60, t % 60);
  }
  return buf;
}

void ProgressBar::Update(uint64_t done, uint64_t count) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(100) && done < total_) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = total_ ? std::min(1.0, static_cast<double>(done) / total_) : 1.0;
  const double rate = elapsed > 0 ? static_cast<double>(count) / elapsed : 0.0;
  const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : NAN;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(out_, "\r[%s] %5.1f%%  %.0f %s/s  elapsed %s  ETA %s   ", bar.c_str(), 100 * frac,
               rate, unit_.c_str(), FormatDuration(elapsed).c_str(), FormatDuration(eta).c_str());
  std::fflush(out_);
}

void ProgressBar::Finish() {
  if (!enabled_) return;
  std::fprintf(out_, "\r%*s\r", 100, "");
  std::fflush(out_);
}

}  // namespace viwid::tool
