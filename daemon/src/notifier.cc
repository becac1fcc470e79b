#include "viwid/daemon/notifier.h"

#include <systemd/sd-daemon.h>

#include <cstdint>

namespace viwid::daemon {

namespace {
// STATUS= is one line of free text; keep it one line and short.
std::string OneLine(const std::string& s) {
  std::string out = s.substr(0, 200);
  for (char& c : out) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return out;
}
}  // namespace

Notifier::Notifier() {
  uint64_t usec = 0;
  // unset_environment = 0: child processes are none of our business, and
  // tests may inspect the variables.
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    watchdog_enabled_ = true;
    watchdog_timeout_ = std::chrono::microseconds(usec);
    watchdog_period_ = std::chrono::microseconds(usec / 2);
  }
}

void Notifier::Ready(const std::string& status) {
  sd_notify(0, ("READY=1\nSTATUS=" + OneLine(status)).c_str());
}

void Notifier::Stopping(const std::string& status) {
  sd_notify(0, ("STOPPING=1\nSTATUS=" + OneLine(status)).c_str());
}

void Notifier::Status(const std::string& status) {
  sd_notify(0, ("STATUS=" + OneLine(status)).c_str());
}

void Notifier::Watchdog() { sd_notify(0, "WATCHDOG=1"); }

}  // namespace viwid::daemon
