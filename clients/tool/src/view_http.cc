#include "viwid/tool/view_http.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace viwid::tool {

namespace {

using HttpClock = std::chrono::steady_clock;

void SetNonBlocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL, 0) | O_NONBLOCK); }

std::string LowerAscii(std::string s) {
  for (char& ch : s) {
    if (ch >= 'A' && ch <= 'Z') ch = static_cast<char>(ch - 'A' + 'a');
  }
  return s;
}

std::string StatusHead(int code, const char* reason, const std::string& type, size_t length) {
  return "HTTP/1.1 " + std::to_string(code) + " " + reason + "\r\nContent-Type: " + type +
         "\r\nContent-Length: " + std::to_string(length) +
         "\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: "
         "close\r\n\r\n";
}

}  // namespace

struct HttpServer::Connection {
  int fd = -1;
  std::string in;
  std::string out;
  size_t out_sent = 0;
  bool stream = false;
  // A stream's first bytes (the opener's snapshot) may exceed the backlog
  // limit by their own size until they are sent: a large snapshot must not
  // close the stream it opens.
  size_t backlog_allowance = 0;
  bool close_after_write = false;
  bool draining = false;  // answered and shut down for writing: reading until the peer closes
  bool dead = false;
  HttpClock::time_point deadline;    // for the request head; then for draining
  HttpClock::time_point last_write;  // for stream heartbeats
};

HttpServer::HttpServer(HttpLimits limits) : limits_(limits) {}

HttpServer::~HttpServer() {
  Stop();
  for (auto& c : connections_) ::close(c->fd);
  if (listen_fd_ >= 0) ::close(listen_fd_);
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

void HttpServer::AddFile(const std::string& path, const std::string& content_type,
                         std::string body) {
  files_[path] = File{content_type, std::move(body)};
}

void HttpServer::SetStream(const std::string& path, std::function<std::string()> opener) {
  stream_path_ = path;
  stream_opener_ = std::move(opener);
}

bool HttpServer::Listen(const std::string& host_port, std::string* error) {
  std::string host, port;
  const size_t colon = host_port.rfind(':');
  if (colon == std::string::npos || colon + 1 == host_port.size()) {
    *error = "--listen wants HOST:PORT, e.g. 127.0.0.1:8080 (got '" + host_port + "')";
    return false;
  }
  host = host_port.substr(0, colon);
  port = host_port.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* res = nullptr;
  const int rc = ::getaddrinfo(host.empty() ? nullptr : host.c_str(), port.c_str(), &hints, &res);
  if (rc != 0) {
    *error = "cannot resolve '" + host_port + "': " + ::gai_strerror(rc);
    return false;
  }
  std::string last_error = "no address";
  for (addrinfo* ai = res; ai; ai = ai->ai_next) {
    const int fd = ::socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC, ai->ai_protocol);
    if (fd < 0) continue;
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    if (::bind(fd, ai->ai_addr, ai->ai_addrlen) != 0 || ::listen(fd, 64) != 0) {
      last_error = std::strerror(errno);
      ::close(fd);
      continue;
    }
    sockaddr_storage bound{};
    socklen_t len = sizeof(bound);
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
    if (bound.ss_family == AF_INET) {
      const auto* a = reinterpret_cast<const sockaddr_in*>(&bound);
      port_ = ntohs(a->sin_port);
      loopback_ = (ntohl(a->sin_addr.s_addr) >> 24) == 127;
    } else if (bound.ss_family == AF_INET6) {
      const auto* a = reinterpret_cast<const sockaddr_in6*>(&bound);
      port_ = ntohs(a->sin6_port);
      loopback_ = IN6_IS_ADDR_LOOPBACK(&a->sin6_addr);
    }
    SetNonBlocking(fd);
    listen_fd_ = fd;
    break;
  }
  ::freeaddrinfo(res);
  if (listen_fd_ < 0) {
    *error = "cannot listen on " + host_port + ": " + last_error;
    return false;
  }
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  return true;
}

void HttpServer::Start() {
  stop_ = false;
  thread_ = std::thread([this] { Loop(); });
}

void HttpServer::Stop() {
  if (!thread_.joinable()) return;
  stop_ = true;
  const uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof(one));
  thread_.join();
}

void HttpServer::Broadcast(std::string bytes) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.push_back(std::move(bytes));
  }
  const uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof(one));
}

HttpStats HttpServer::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void HttpServer::Loop() {
  std::vector<pollfd> fds;
  while (!stop_) {
    fds.clear();
    fds.push_back({listen_fd_, POLLIN, 0});
    fds.push_back({wake_fd_, POLLIN, 0});
    for (auto& c : connections_) {
      short events = POLLIN;
      if (c->out.size() > c->out_sent) events |= POLLOUT;
      fds.push_back({c->fd, events, 0});
    }
    ::poll(fds.data(), fds.size(), 250);
    if (stop_) break;
    if (fds[1].revents & POLLIN) {
      uint64_t v;
      [[maybe_unused]] const ssize_t n = ::read(wake_fd_, &v, sizeof(v));
    }
    std::vector<std::string> pending;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending.swap(pending_);
    }
    // Connections are only added after this pass, so fds[i + 2] is connections_[i].
    const size_t n_polled = connections_.size();
    for (size_t i = 0; i < n_polled; ++i) {
      Connection* c = connections_[i].get();
      const short re = fds[i + 2].revents;
      if (re & (POLLERR | POLLNVAL)) {
        c->dead = true;
        continue;
      }
      if (re & (POLLIN | POLLHUP)) OnReadable(c);
      if (!c->dead && (re & POLLOUT)) Flush(c);
    }
    const auto now = HttpClock::now();
    for (auto& c : connections_) {
      if (c->dead) continue;
      if (c->stream) {
        for (const std::string& p : pending) c->out += p;
        if (pending.empty() &&
            now - c->last_write > std::chrono::milliseconds(limits_.heartbeat_ms)) {
          c->out += ": ping\n\n";
        }
        if (c->out.size() - c->out_sent > limits_.max_stream_backlog_bytes + c->backlog_allowance) {
          c->dead = true;
          std::lock_guard<std::mutex> lock(mutex_);
          ++stats_.streams_dropped;
          continue;
        }
        Flush(c.get());
      } else if (now > c->deadline) {
        // No complete request in time: 408. An answer that its reader does
        // not take, or a half-closed connection the peer keeps open: close.
        if (c->close_after_write) {
          c->dead = true;
        } else {
          Refuse(c.get(), 408, "Request Timeout", &HttpStats::timed_out);
        }
      }
    }
    if (fds[0].revents & POLLIN) Accept();
    for (size_t i = 0; i < connections_.size();) {
      if (connections_[i]->dead) {
        if (connections_[i]->stream) --open_streams_;
        ::close(connections_[i]->fd);
        connections_[i] = std::move(connections_.back());
        connections_.pop_back();
      } else {
        ++i;
      }
    }
  }
}

void HttpServer::Accept() {
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;  // EAGAIN: none left; anything else: try at the next readiness
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.connections;
    }
    if (static_cast<int>(connections_.size()) >= limits_.max_connections) {
      // Best effort: one non-blocking write of a tiny answer, then close.
      const std::string body = "too many connections\n";
      const std::string r =
          StatusHead(503, "Service Unavailable", "text/plain", body.size()) + body;
      [[maybe_unused]] const ssize_t n = ::send(fd, r.data(), r.size(), MSG_NOSIGNAL);
      ::close(fd);
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.refused_busy;
      continue;
    }
    auto c = std::make_unique<Connection>();
    c->fd = fd;
    c->deadline = HttpClock::now() + std::chrono::milliseconds(limits_.request_timeout_ms);
    c->last_write = HttpClock::now();
    connections_.push_back(std::move(c));
  }
}

void HttpServer::OnReadable(Connection* c) {
  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(c->fd, buf, sizeof(buf), 0);
    if (n == 0) {  // the peer closed: nothing more to answer
      c->dead = true;
      return;
    }
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) c->dead = true;
      return;
    }
    // A stream or an answered request: whatever else the peer sends is ignored.
    if (c->stream || c->close_after_write) continue;
    c->in.append(buf, static_cast<size_t>(n));
    size_t end = c->in.find("\r\n\r\n");
    size_t end_len = 4;
    if (end == std::string::npos) {
      end = c->in.find("\n\n");
      end_len = 2;
    }
    if (end != std::string::npos && end + end_len <= limits_.max_request_bytes) {
      HandleRequest(c, end);
      continue;
    }
    if (c->in.size() > limits_.max_request_bytes) {
      Refuse(c, 431, "Request Header Fields Too Large", &HttpStats::too_large);
      continue;
    }
  }
}

void HttpServer::Respond(Connection* c, const std::string& head_and_body) {
  c->out += head_and_body;
  c->close_after_write = true;
  c->deadline = HttpClock::now() + std::chrono::milliseconds(limits_.request_timeout_ms);
  c->in.clear();
  Flush(c);
}

void HttpServer::Refuse(Connection* c, int code, const char* reason, uint64_t HttpStats::*counter) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++(stats_.*counter);
  }
  const std::string body = std::to_string(code) + " " + reason + "\n";
  Respond(c, StatusHead(code, reason, "text/plain", body.size()) + body);
}

bool HttpServer::HostAllowed(const std::string& host) const {
  if (!loopback_) return true;
  const std::string p = ":" + std::to_string(port_);
  return host == "127.0.0.1" + p || host == "localhost" + p || host == "[::1]" + p;
}

void HttpServer::HandleRequest(Connection* c, size_t head_end) {
  const std::string head = c->in.substr(0, head_end);
  const size_t line_end = head.find('\n');
  std::string line = head.substr(0, line_end);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  // METHOD SP TARGET SP HTTP/1.x
  const size_t s1 = line.find(' ');
  const size_t s2 = s1 == std::string::npos ? s1 : line.find(' ', s1 + 1);
  if (s2 == std::string::npos || line.compare(s2 + 1, 7, "HTTP/1.") != 0 || line.size() != s2 + 9) {
    Refuse(c, 400, "Bad Request", &HttpStats::bad_request);
    return;
  }
  const std::string method = line.substr(0, s1);
  std::string target = line.substr(s1 + 1, s2 - s1 - 1);
  if (method != "GET" && method != "HEAD") {
    Refuse(c, 405, "Method Not Allowed", &HttpStats::bad_request);
    return;
  }
  std::string host;
  size_t pos = line_end;
  while (pos != std::string::npos && pos < head.size()) {
    const size_t next = head.find('\n', pos + 1);
    std::string h =
        head.substr(pos + 1, next == std::string::npos ? std::string::npos : next - pos - 1);
    if (!h.empty() && h.back() == '\r') h.pop_back();
    const size_t colon = h.find(':');
    if (colon != std::string::npos && LowerAscii(h.substr(0, colon)) == "host") {
      host = h.substr(colon + 1);
      while (!host.empty() && (host.front() == ' ' || host.front() == '\t')) host.erase(0, 1);
      while (!host.empty() && (host.back() == ' ' || host.back() == '\t')) host.pop_back();
    }
    pos = next;
  }
  if (!HostAllowed(host)) {
    Refuse(c, 403, "Forbidden", &HttpStats::forbidden_host);
    return;
  }
  const size_t q = target.find('?');
  if (q != std::string::npos) target.resize(q);
  if (!stream_path_.empty() && target == stream_path_ && method == "GET") {
    if (open_streams_.load() >= limits_.max_streams) {
      Refuse(c, 503, "Service Unavailable", &HttpStats::refused_busy);
      return;
    }
    ++open_streams_;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.streams_opened;
    }
    c->stream = true;
    c->in.clear();
    c->out +=
        "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n"
        "X-Content-Type-Options: nosniff\r\n\r\n";
    // The browser retries a lost stream after 1 s.
    c->out += "retry: 1000\n\n";
    c->out += stream_opener_();
    c->backlog_allowance = c->out.size();
    Flush(c);
    return;
  }
  const auto it = files_.find(target);
  if (it == files_.end()) {
    Refuse(c, 404, "Not Found", &HttpStats::not_found);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.responses;
  }
  std::string r = StatusHead(200, "OK", it->second.content_type, it->second.body.size());
  if (method == "GET") r += it->second.body;
  Respond(c, r);
}

void HttpServer::Flush(Connection* c) {
  while (c->out_sent < c->out.size()) {
    const ssize_t n =
        ::send(c->fd, c->out.data() + c->out_sent, c->out.size() - c->out_sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) c->dead = true;
      break;
    }
    c->out_sent += static_cast<size_t>(n);
    c->last_write = HttpClock::now();
  }
  if (c->out_sent == c->out.size()) {
    c->out.clear();
    c->out_sent = 0;
    c->backlog_allowance = 0;
    if (c->close_after_write && !c->draining) {
      // Closing with unread input would reset the connection and could
      // destroy the answer in flight; half-close and read on for a moment.
      ::shutdown(c->fd, SHUT_WR);
      c->draining = true;
      c->deadline = HttpClock::now() + std::chrono::seconds(1);
    }
  } else if (c->out_sent > (1u << 20)) {
    c->out.erase(0, c->out_sent);
    c->out_sent = 0;
  }
}

}  // namespace viwid::tool
