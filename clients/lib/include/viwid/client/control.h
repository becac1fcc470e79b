// Control requests to a daemon (REQ -> its REP; viwid.v1.Request / Reply).
//
// Every call has a timeout. A REQ socket whose reply never came is stuck (it
// may not send again), so on timeout the socket is closed and a new one
// connected before the retry — ZeroMQ's "lazy pirate" pattern. A reply
// carrying another request_id (a late answer to an abandoned request) is
// discarded.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "viwid/client/endpoints.h"
#include "viwid/client/result.h"
#include "viwid/v1/control.pb.h"

namespace viwid::client {

struct ControlOptions {
  SocketOptions socket;
  int timeout_ms = 2000;  // per attempt
  int attempts = 3;       // total tries before giving up
};

class ControlClient {
 public:
  explicit ControlClient(const std::string& endpoint, const ControlOptions& options = {});
  ~ControlClient();
  ControlClient(const ControlClient&) = delete;
  ControlClient& operator=(const ControlClient&) = delete;

  // Sends `request` (its request_id is assigned here) and returns the reply.
  // Error: no reply after all attempts, or a reply that does not parse. A reply
  // with ok = false is returned as a value: the caller reads reply.error().
  Result<v1::Reply> Call(v1::Request request);

  // Convenience wrappers; they turn ok = false into an error as well.
  Result<v1::Status> Status();
  Result<v1::ApMap> GetMap();
  Result<std::string> SaveMap(const std::string& path = "");  // the file written
  Result<std::string> LoadMap(const std::string& path = "");  // the file read
  Result<bool> Reset(bool keep_map);

  const std::string& endpoint() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace viwid::client
