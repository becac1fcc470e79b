// systemd notification: with NOTIFY_SOCKET pointing at a datagram socket the
// test owns, READY=1 arrives once the sockets are bound, WATCHDOG=1 keeps
// arriving at half of WATCHDOG_USEC, and STOPPING=1 at shutdown.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "daemon_harness.h"

namespace viwid::daemon::testing {
namespace {

class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) : path_(path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof(addr.sun_path), "%s", path.c_str());
    bound_ = bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
    timeval tv{0, 100 * 1000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  }
  ~NotifySocket() {
    close(fd_);
    unlink(path_.c_str());
  }
  bool bound() const { return bound_; }
  // Datagrams received until `until` holds or `timeout` passes.
  template <typename Pred>
  std::vector<std::string> ReadUntil(Pred until, std::chrono::milliseconds timeout) {
    std::vector<std::string> got;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    char buf[4096];
    while (std::chrono::steady_clock::now() < deadline && !until(got)) {
      const ssize_t n = recv(fd_, buf, sizeof(buf), 0);
      if (n > 0) got.emplace_back(buf, static_cast<size_t>(n));
    }
    return got;
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

size_t Count(const std::vector<std::string>& msgs, const std::string& what) {
  size_t n = 0;
  for (const auto& m : msgs) n += m.find(what) != std::string::npos;
  return n;
}

TEST(DaemonNotify, ReadyWatchdogAndStopping) {
  DaemonProcess d;
  NotifySocket ns(d.dir() + "/notify.sock");
  ASSERT_TRUE(ns.bound());
  std::string error;
  ASSERT_TRUE(
      d.Start(&error, {}, {"NOTIFY_SOCKET=" + d.dir() + "/notify.sock", "WATCHDOG_USEC=400000"}))
      << error;
  // Start() returned once control answered; READY=1 was sent before that.
  auto msgs =
      ns.ReadUntil([](const std::vector<std::string>& m) { return Count(m, "WATCHDOG=1") >= 3; },
                   std::chrono::seconds(5));
  ASSERT_GE(Count(msgs, "READY=1"), 1u);
  EXPECT_NE(msgs.front().find("READY=1"), std::string::npos) << msgs.front();
  EXPECT_GE(Count(msgs, "WATCHDOG=1"), 3u);
  EXPECT_NE(d.Log().find("systemd watchdog: ping every 200 ms"), std::string::npos) << d.Log();
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
  msgs = ns.ReadUntil([](const std::vector<std::string>& m) { return Count(m, "STOPPING=1") > 0; },
                      std::chrono::seconds(1));
  EXPECT_EQ(Count(msgs, "STOPPING=1"), 1u);
}

}  // namespace
}  // namespace viwid::daemon::testing
