// The service manager's side of sd_notify(3) for tests: an AF_UNIX datagram
// socket the test owns, whose path goes into NOTIFY_SOCKET. Each datagram is
// one notification ("READY=1\nSTATUS=...").
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace viwid::deploy_test {

struct Notification {
  std::chrono::steady_clock::time_point received;
  std::string text;
  bool Has(const std::string& assignment) const;  // e.g. "READY=1", one line of the text
};

class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path);
  ~NotifySocket();
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  bool ok() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }
  // Receives datagrams into notifications() until `done(last one)` is true or
  // `timeout` passes; returns whether `done` was satisfied. `on_each` runs
  // right after each datagram arrives (before the next is read), so a test can
  // look at the world at the moment of a notification.
  bool ReadUntil(const std::function<bool(const Notification&)>& done,
                 std::chrono::milliseconds timeout,
                 const std::function<void(const Notification&)>& on_each = nullptr);
  const std::vector<Notification>& notifications() const { return got_; }
  size_t Count(const std::string& assignment) const;

 private:
  std::string path_;
  int fd_ = -1;
  std::vector<Notification> got_;
};

}  // namespace viwid::deploy_test
