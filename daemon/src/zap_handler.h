// Internal: CurveZMQ authentication of the daemon's TCP sockets. Owns the ZAP
// handler (a REP socket on inproc://zeromq.zap.01 in the daemon's context) and
// one monitor per CURVE socket, all served by one thread of its own, so that
// an authentication never waits on (or holds up) the data path.
//
// The allowed-clients directory is re-read for every ZAP request (every
// connection attempt; requests queued together share one read): adding a key
// file lets that client in at its next attempt, removing one keeps its new
// connections out. Connections already authenticated stay up until they
// close (restart viwidd to cut them).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "runtime.h"
#include "viwid/io/curve_keys.h"

namespace viwid::daemon {

// Counts (in rejected: auth/handshake_failed, auth/handshake_incomplete) and
// logs at a limited rate one failed CurveZMQ handshake that a socket monitor
// reported on `endpoint`; other events are ignored.
void CountCurveHandshakeFailure(Runtime* rt, const std::string& endpoint, uint16_t event,
                                uint32_t value);

class ZapHandler {
 public:
  // Binds the ZAP endpoint in `context`; this must happen before any CURVE
  // socket binds. Throws zmq::error_t when it cannot (another handler bound).
  ZapHandler(zmq::context_t& context, std::string allowed_clients_dir, Runtime* rt);
  ~ZapHandler();  // Stop()
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;

  // Counts the failed handshakes of a CURVE socket (a client without a key,
  // with the wrong server key, or not speaking CURVE never reaches ZAP).
  // Call before the socket moves to its thread and before Start().
  void Watch(zmq::socket_t& socket, const std::string& endpoint);

  void Start();
  // Joins the thread and closes the sockets. Call only once every CURVE
  // socket is closed: libzmq lets CURVE clients in unchecked when no handler
  // is bound (unless ZMQ_ZAP_ENFORCE_DOMAIN could be set, see daemon.cc).
  void Stop();

 private:
  struct Monitor {
    zmq::socket_t socket;
    std::string endpoint;  // the daemon endpoint it watches
  };
  // The allowed clients as read at one wakeup (see Run()).
  struct AllowedSnapshot {
    bool readable = false;
    io::AllowedClientKeys keys;
    std::string error;
  };
  void Run();
  void HandleRequest(std::optional<AllowedSnapshot>* allowed);
  void HandleMonitorEvent(Monitor* m);

  zmq::context_t& context_;
  const std::string allowed_dir_;
  Runtime* const rt_;
  zmq::socket_t zap_;
  std::vector<Monitor> monitors_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

}  // namespace viwid::daemon
