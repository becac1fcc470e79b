// The small HTTP/1.1 server behind `viwid view`: a fixed set of in-memory
// files and one server-sent-events stream, served by one thread polling
// non-blocking sockets.
//
// Why not a library: Debian 12's cpp-httplib (0.11.4) runs one pool thread per
// open connection, so each event stream holds a thread; its task queue is
// unbounded and cannot refuse a connection; its header limits are fixed when
// Debian compiles it. This server needs only GET of a few paths, and what it
// must guarantee — a hard cap on connections and streams, on request bytes
// and time, on what a slow reader can make it buffer — is simplest to hold
// when the loop is ours.
//
// Every request is untrusted: anything but `GET`/`HEAD` of a known path with
// a complete request head within the limits is answered with an error status
// (400, 403, 404, 405, 408, 431, 503) and the connection closed; it never
// affects the streams. One response per connection (Connection: close), so
// there is no pipelining or keep-alive state to get wrong.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace viwid::tool {

struct HttpLimits {
  int max_connections = 32;         // open sockets, streams included; beyond: 503 and close
  int max_streams = 8;              // concurrent event streams; beyond: 503
  size_t max_request_bytes = 8192;  // request line and headers; beyond: 431
  int request_timeout_ms = 5000;    // to send a complete request head; beyond: 408
  // Unsent bytes a stream may queue (a reader that stops reading); beyond it
  // the stream is closed (its EventSource reconnects and starts afresh).
  size_t max_stream_backlog_bytes = 16u << 20;
  int heartbeat_ms = 10000;  // a comment line on idle streams (finds dead peers)
};

// Counters of what the server did; read with HttpServer::stats().
struct HttpStats {
  uint64_t connections = 0;      // accepted sockets
  uint64_t responses = 0;        // files served (200)
  uint64_t streams_opened = 0;   // event streams started
  uint64_t streams_dropped = 0;  // closed for exceeding the backlog
  uint64_t refused_busy = 0;     // 503: too many connections or streams
  uint64_t bad_request = 0;      // 400 / 405: not a GET/HEAD request line
  uint64_t not_found = 0;        // 404
  uint64_t forbidden_host = 0;   // 403: a Host header that is not this loopback server
  uint64_t too_large = 0;        // 431
  uint64_t timed_out = 0;        // 408
};

class HttpServer {
 public:
  explicit HttpServer(HttpLimits limits = {});
  ~HttpServer();  // stops the thread, closes every socket
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Serves `body` at `path` ("/", "/view.js"). Before Start().
  void AddFile(const std::string& path, const std::string& content_type, std::string body);
  // Serves an event stream at `path`; `opener` returns the first bytes each
  // new stream gets (called on the server thread). Before Start().
  void SetStream(const std::string& path, std::function<std::string()> opener);

  // Binds "HOST:PORT" (IPv6 as "[::1]:8080"; port 0 picks a free one). On a
  // loopback address, requests must name the server in their Host header
  // (127.0.0.1, localhost or [::1], with the port): a web page elsewhere
  // cannot read the stream through DNS rebinding. False with *error.
  bool Listen(const std::string& host_port, std::string* error);
  int port() const { return port_; }
  void Start();
  void Stop();

  // Sends `bytes` (one or more complete events) to every open stream.
  // Thread-safe; never blocks on a slow reader.
  void Broadcast(std::string bytes);
  HttpStats stats() const;
  int open_streams() const { return open_streams_.load(); }

 private:
  struct Connection;
  struct File {
    std::string content_type;
    std::string body;
  };
  void Loop();
  void Accept();
  void OnReadable(Connection* c);
  void Respond(Connection* c, const std::string& head_and_body);
  void Refuse(Connection* c, int code, const char* reason, uint64_t HttpStats::*counter);
  void HandleRequest(Connection* c, size_t head_end);
  bool HostAllowed(const std::string& host) const;
  void Flush(Connection* c);

  HttpLimits limits_;
  std::map<std::string, File> files_;
  std::string stream_path_;
  std::function<std::string()> stream_opener_;
  int listen_fd_ = -1;
  int wake_fd_ = -1;
  int port_ = 0;
  bool loopback_ = false;
  std::vector<std::unique_ptr<Connection>> connections_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> open_streams_{0};
  mutable std::mutex mutex_;  // guards pending_ and stats_
  std::vector<std::string> pending_;
  HttpStats stats_;
};

}  // namespace viwid::tool
