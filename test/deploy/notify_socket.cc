#include "notify_socket.h"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>

#include "deploy_util.h"

namespace viwid::deploy_test {

bool Notification::Has(const std::string& assignment) const {
  for (const std::string& line : SplitLines(text)) {
    if (line == assignment) return true;
  }
  return false;
}

NotifySocket::NotifySocket(const std::string& path) : path_(path) {
  sockaddr_un addr{};
  if (path.size() >= sizeof(addr.sun_path)) return;
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return;
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  if (bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    close(fd);
    return;
  }
  fd_ = fd;
}

NotifySocket::~NotifySocket() {
  if (fd_ < 0) return;
  close(fd_);
  unlink(path_.c_str());
}

bool NotifySocket::ReadUntil(const std::function<bool(const Notification&)>& done,
                             std::chrono::milliseconds timeout,
                             const std::function<void(const Notification&)>& on_each) {
  if (fd_ < 0) return false;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  char buf[4096];
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(std::min<int64_t>(left.count(), 100))) <= 0) continue;
    const ssize_t n = recv(fd_, buf, sizeof(buf), 0);
    if (n <= 0) continue;
    got_.push_back({std::chrono::steady_clock::now(), std::string(buf, static_cast<size_t>(n))});
    if (on_each) on_each(got_.back());
    if (done(got_.back())) return true;
  }
}

size_t NotifySocket::Count(const std::string& assignment) const {
  return static_cast<size_t>(std::count_if(
      got_.begin(), got_.end(), [&](const Notification& n) { return n.Has(assignment); }));
}

}  // namespace viwid::deploy_test
