// Sends sensor data to a daemon: one viwid.v1.Envelope per ZeroMQ message on
// a PUSH socket connected to the daemon's PULL input.
//
// Why PUSH: several producers (CSI radio, odometry bridge, a replay) can feed
// one daemon at once and ZeroMQ fair-queues them; a producer started before
// the daemon simply queues until the daemon appears (up to the high-water
// mark). When the daemon's own queues are full it drops and counts (status
// "dropped"); a producer that must not lose data (replay --fast) limits the
// messages in flight itself, see viwid::client::ControlClient::Status.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "viwid/client/endpoints.h"
#include "viwid/v1/envelope.pb.h"

namespace viwid::client {

struct PublisherOptions {
  SocketOptions socket;
  int send_hwm = 10000;  // messages queued in this process before Send waits
};

class Publisher {
 public:
  // Connects to `endpoint` (e.g. DefaultEndpoints().input). Connecting never
  // fails for a well-formed endpoint, even with no daemon yet; a malformed
  // endpoint throws std::runtime_error.
  explicit Publisher(const std::string& endpoint, const PublisherOptions& options = {});
  ~Publisher();
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  // Queues one message. timeout_ms < 0 waits as long as needed, 0 never waits.
  // Returns false when the message could not be queued in time (nothing sent).
  bool Send(const v1::Envelope& envelope, int timeout_ms = -1);
  bool SendOdometry(const v1::Odometry& odometry, int timeout_ms = -1);
  bool SendCsi(const v1::CsiPacket& packet, int timeout_ms = -1);
  bool SendBearing(const v1::Bearing& bearing, int timeout_ms = -1);
  // Sends bytes as they are: an already serialized envelope (e.g. straight
  // from a recording), or anything at all for robustness tests.
  bool SendBytes(const std::string& bytes, int timeout_ms = -1);

  uint64_t sent() const;  // messages queued so far

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace viwid::client
