// systemd notification (sd_notify): readiness, watchdog, stopping, status text.
// Without NOTIFY_SOCKET (not started by systemd, or Type= not notify) every
// call is a cheap no-op.
#pragma once

#include <chrono>
#include <string>

namespace viwid::daemon {

class Notifier {
 public:
  Notifier();
  void Ready(const std::string& status);  // READY=1 + STATUS=
  void Stopping(const std::string& status);
  void Status(const std::string& status);
  void Watchdog();  // WATCHDOG=1

  // Whether the service manager expects watchdog pings, and the interval at
  // which to send them (half of WATCHDOG_USEC, as sd_watchdog_enabled(3)
  // recommends).
  bool watchdog_enabled() const { return watchdog_enabled_; }
  std::chrono::microseconds watchdog_period() const { return watchdog_period_; }
  std::chrono::microseconds watchdog_timeout() const { return watchdog_timeout_; }

 private:
  bool watchdog_enabled_ = false;
  std::chrono::microseconds watchdog_period_{0};
  std::chrono::microseconds watchdog_timeout_{0};
};

}  // namespace viwid::daemon
