#include "viwid/tool/udp_listener.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace viwid::tool {

bool SplitHostPort(const std::string& host_port, std::string* host, uint16_t* port) {
  const size_t colon = host_port.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == host_port.size()) return false;
  const std::string p = host_port.substr(colon + 1);
  if (p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos) return false;
  const long v = std::strtol(p.c_str(), nullptr, 10);
  if (v > 65535) return false;
  *host = host_port.substr(0, colon);
  *port = static_cast<uint16_t>(v);
  return true;
}

UdpListener::UdpListener(const std::string& host_port) {
  std::string host;
  uint16_t port = 0;
  if (!SplitHostPort(host_port, &host, &port)) {
    throw std::runtime_error("'" + host_port + "' is not HOST:PORT (e.g. 0.0.0.0:5500)");
  }
  addrinfo hints{};
  hints.ai_family = AF_INET;  // nexmon_csi sends IPv4 broadcasts
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* res = nullptr;
  if (const int rc = getaddrinfo(host.c_str(), nullptr, &hints, &res); rc != 0) {
    throw std::runtime_error("cannot resolve '" + host + "': " + gai_strerror(rc));
  }
  sockaddr_in addr{};
  std::memcpy(&addr, res->ai_addr, sizeof(addr));
  freeaddrinfo(res);
  addr.sin_port = htons(port);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  // Bursts of four frames per packet at a few hundred packets per second:
  // a larger receive buffer rides out a slow moment of the daemon's socket.
  const int rcvbuf = 4 << 20;
  (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("cannot bind UDP " + host_port + ": " + std::strerror(e));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof(bound);
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  char ip[INET_ADDRSTRLEN] = "?";
  ::inet_ntop(AF_INET, &bound.sin_addr, ip, sizeof(ip));
  bound_ = std::string(ip) + ":" + std::to_string(ntohs(bound.sin_port));
}

UdpListener::~UdpListener() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpListener::Receive(int timeout_ms, std::vector<uint8_t>* data, int64_t* t_ns) {
  pollfd p{fd_, POLLIN, 0};
  const int n = ::poll(&p, 1, timeout_ms);
  if (n < 0) {
    if (errno == EINTR) return false;
    throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
  }
  if (n == 0) return false;
  data->resize(65536);  // larger than any UDP payload
  const ssize_t got = ::recv(fd_, data->data(), data->size(), MSG_DONTWAIT);
  if (got < 0) {
    if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) return false;
    throw std::runtime_error(std::string("recv: ") + std::strerror(errno));
  }
  data->resize(static_cast<size_t>(got));
  *t_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
              std::chrono::system_clock::now().time_since_epoch())
              .count();
  return true;
}

}  // namespace viwid::tool
