#include "zap_handler.h"

#include <glog/logging.h>

#include <cstdio>
#include <cstring>
#include <zmq_addon.hpp>

#include "viwid/daemon/zap_protocol.h"

namespace viwid::daemon {
namespace {

constexpr auto kPollTimeout = std::chrono::milliseconds(100);
// Per wakeup: a flood of requests must not starve the stop flag.
constexpr int kMaxRequestsPerWakeup = 256;

std::string Hex(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%x", v);
  return buf;
}

}  // namespace

ZapHandler::ZapHandler(zmq::context_t& context, std::string allowed_clients_dir, Runtime* rt)
    : context_(context),
      allowed_dir_(std::move(allowed_clients_dir)),
      rt_(rt),
      zap_(context, zmq::socket_type::rep) {
  zap_.set(zmq::sockopt::linger, 0);
  // A reply goes to libzmq's own session over inproc; it can only wait if
  // that pipe is full. A REP that failed to reply could never take the next
  // request, so wait (bounded) rather than give up at once.
  zap_.set(zmq::sockopt::sndtimeo, 1000);
  zap_.bind(kZapEndpoint);
}

ZapHandler::~ZapHandler() { Stop(); }

void ZapHandler::Watch(zmq::socket_t& socket, const std::string& endpoint) {
  const std::string monitor_endpoint =
      "inproc://viwid-auth-monitor-" + std::to_string(monitors_.size());
  if (zmq_socket_monitor(
          socket.handle(), monitor_endpoint.c_str(),
          ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) != 0) {
    throw zmq::error_t();
  }
  Monitor m{zmq::socket_t(context_, zmq::socket_type::pair), endpoint};
  m.socket.set(zmq::sockopt::linger, 0);
  m.socket.connect(monitor_endpoint);
  monitors_.push_back(std::move(m));
}

void ZapHandler::Start() {
  thread_ = std::thread([this] { Run(); });
}

void ZapHandler::Stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  monitors_.clear();
  zap_.close();
}

void ZapHandler::Run() {
  std::vector<zmq::pollitem_t> items;
  items.push_back({zap_.handle(), 0, ZMQ_POLLIN, 0});
  for (Monitor& m : monitors_) items.push_back({m.socket.handle(), 0, ZMQ_POLLIN, 0});
  while (!stop_.load()) {
    try {
      zmq::poll(items.data(), items.size(), kPollTimeout);
      // One directory read serves every request queued at this wakeup: a
      // read costs per file, and a flood of handshakes (or requests of
      // clients long gone) must not turn into one read each, starving the
      // allowed clients behind them and holding up Stop() for minutes.
      std::optional<AllowedSnapshot> allowed;
      for (int n = 0;
           n < kMaxRequestsPerWakeup && !stop_.load() && (items[0].revents & ZMQ_POLLIN) != 0;
           ++n) {
        HandleRequest(&allowed);
        items[0].revents = zap_.get(zmq::sockopt::events) & ZMQ_POLLIN;
      }
      for (size_t i = 1; i < items.size(); ++i) {
        if ((items[i].revents & ZMQ_POLLIN) != 0) HandleMonitorEvent(&monitors_[i - 1]);
      }
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) LOG(ERROR) << "CurveZMQ authentication: " << e.what();
    }
  }
}

void ZapHandler::HandleRequest(std::optional<AllowedSnapshot>* allowed) {
  std::vector<zmq::message_t> frames;
  if (!zmq::recv_multipart(zap_, std::back_inserter(frames), zmq::recv_flags::dontwait)) return;
  std::vector<std::string> request;
  request.reserve(frames.size());
  for (const auto& f : frames) request.push_back(f.to_string());

  if (!*allowed) {
    AllowedSnapshot& a = allowed->emplace();
    a.readable = io::ReadAllowedClientKeys(allowed_dir_, &a.keys, &a.error);
    for (const std::string& problem : a.keys.problems) {
      rt_->reject_log.Log("auth/key_file", problem + "; that file allows nobody");
    }
    if (!a.readable) a.keys = io::AllowedClientKeys();
  }
  const bool readable = (*allowed)->readable;
  const std::string& error = (*allowed)->error;
  ZapDecision d = DecideZap(request, (*allowed)->keys);
  if (d.outcome == ZapDecision::Outcome::kAllowed) {
    rt_->counters.other.Add("auth/allowed");
    VLOG(1) << "CurveZMQ: allowed client '" << d.client_name << "' from " << d.address;
  } else if (!readable && d.outcome == ZapDecision::Outcome::kUnknownKey) {
    // Fail closed: no readable directory, nobody gets in.
    rt_->counters.rejected.Add("auth/keys_unreadable");
    rt_->reject_log.Log("auth/keys_unreadable", error + "; denying every client");
  } else {
    rt_->counters.rejected.Add(DenialCounter(d.outcome));
    rt_->reject_log.Log(DenialCounter(d.outcome),
                        "CurveZMQ client from " + (d.address.empty() ? "?" : d.address) +
                            (d.client_key.empty() ? "" : " with public key " + d.client_key) +
                            " denied: " + d.why);
  }
  std::vector<zmq::const_buffer> reply;
  for (const std::string& f : d.reply) reply.push_back(zmq::buffer(f));
  if (!zmq::send_multipart(zap_, reply)) {
    rt_->counters.dropped.Add("zap_reply");
  }
}

void ZapHandler::HandleMonitorEvent(Monitor* m) {
  // A monitor message: [uint16 event, uint32 value][affected endpoint].
  std::vector<zmq::message_t> frames;
  if (!zmq::recv_multipart(m->socket, std::back_inserter(frames), zmq::recv_flags::dontwait) ||
      frames.empty() || frames[0].size() < 6) {
    return;
  }
  uint16_t event = 0;
  uint32_t value = 0;
  std::memcpy(&event, frames[0].data(), sizeof(event));
  std::memcpy(&value, static_cast<const char*>(frames[0].data()) + 2, sizeof(value));
  CountCurveHandshakeFailure(rt_, m->endpoint, event, value);
}

void CountCurveHandshakeFailure(Runtime* rt, const std::string& endpoint, uint16_t event,
                                uint32_t value) {
  if (event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) {
    rt->counters.rejected.Add("auth/handshake_failed");
    rt->reject_log.Log("auth/handshake_failed",
                       "a client's CurveZMQ handshake on " + endpoint +
                           " failed (no client keys, the wrong server key, or not CURVE; "
                           "libzmq protocol error " +
                           Hex(value) + ")");
  } else if (event == ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL) {
    // The peer went away (or timed out) before finishing the handshake: a
    // client giving up, a port scan. Unauthenticated all the same.
    rt->counters.rejected.Add("auth/handshake_incomplete");
    rt->reject_log.Log("auth/handshake_incomplete",
                       "a connection to " + endpoint +
                           " closed before its CurveZMQ handshake completed (errno " +
                           std::to_string(value) + ")");
  }
}

}  // namespace viwid::daemon
