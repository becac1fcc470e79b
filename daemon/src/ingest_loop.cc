#include "ingest_loop.h"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>

#include "viwid/io/validate.h"
#include "zap_handler.h"

namespace viwid::daemon {

namespace {

constexpr auto kReceiveTimeout = std::chrono::milliseconds(100);
// The connection monitor is looked at no more often than this while input
// flows (and after every idle receive timeout): each look is a zero-timeout
// poll, two system calls, which once per wake-up (hundreds per second with CSI)
// was a visible share of the ingest thread's CPU. Connection events are
// rare and only counted, so 50 ms late is harmless.
constexpr auto kMonitorPeriod = std::chrono::milliseconds(50);

// Producer connections as libzmq sees them (a socket monitor on the PULL
// socket). A producer that dies in the middle of a message shows up only
// here: libzmq discards the incomplete message (it never reaches recv), and
// the connection's end is counted. Counters "input/connections_accepted",
// "input/disconnects", "input/handshake_failures" (garbage or a wrong
// protocol instead of ZMTP; with CurveZMQ also refused keys) and the gauge
// "input/producers_connected".
class ConnectionMonitor : public zmq::monitor_t {
 public:
  ConnectionMonitor(Runtime* rt, zmq::socket_t& socket) : rt_(rt) {
    try {
      init(socket, "inproc://viwidd-input-monitor",
           ZMQ_EVENT_ACCEPTED | ZMQ_EVENT_DISCONNECTED | ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL |
               ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL | ZMQ_EVENT_HANDSHAKE_FAILED_AUTH);
      active_ = true;
    } catch (const zmq::error_t& e) {
      LOG(WARNING) << "ingest: no connection monitor (" << e.what()
                   << "); producer connections are not counted";
    }
  }
  // Handles the events that are waiting, without blocking. The monitor only
  // counts connections: should libzmq fail it (zmq::poll throws on any
  // error), it is switched off with a message instead of ending the ingest
  // thread — an exception out of a thread function aborts the process.
  void Poll() {
    try {
      while (active_ && check_event(0)) {
      }
    } catch (const zmq::error_t& e) {
      active_ = false;
      rt_->counters.other.Add("input/monitor_failures");
      LOG(ERROR) << "ingest: the connection monitor failed (" << e.what()
                 << "); producer connections are no longer counted";
    }
  }

 private:
  void on_event_accepted(const zmq_event_t&, const char*) override {
    rt_->counters.other.Add("input/connections_accepted");
    Gauge(+1);
  }
  void on_event_disconnected(const zmq_event_t&, const char*) override {
    rt_->counters.other.Add("input/disconnects");
    Gauge(-1);
  }
  void on_event_handshake_failed_no_detail(const zmq_event_t& e, const char* addr) override {
    HandshakeFailed(e, addr);
  }
  void on_event_handshake_failed_protocol(const zmq_event_t& e, const char* addr) override {
    HandshakeFailed(e, addr);
  }
  void on_event_handshake_failed_auth(const zmq_event_t& e, const char* addr) override {
    HandshakeFailed(e, addr);
  }
  void HandshakeFailed(const zmq_event_t& e, const char* addr) {
    if (!rt_->curve_input_endpoint.empty()) {
      CountCurveHandshakeFailure(rt_, rt_->curve_input_endpoint, e.event,
                                 static_cast<uint32_t>(e.value));
    }
    rt_->counters.other.Add("input/handshake_failures");
    rt_->reject_log.Log("input/handshake_failure",
                        std::string("a peer on ") + addr + " did not complete the ZMTP handshake");
  }
  void Gauge(int delta) {
    connected_ = std::max<int64_t>(0, connected_ + delta);
    rt_->counters.other.Set("input/producers_connected", static_cast<uint64_t>(connected_));
  }

  Runtime* rt_;
  bool active_ = false;
  int64_t connected_ = 0;
};

class Ingest {
 public:
  Ingest(Runtime* rt, zmq::socket_t socket)
      : rt_(rt),
        socket_(std::move(socket)),
        monitor_(rt, socket_),
        max_bytes_(rt->config.limits().max_message_bytes()) {}

  void Run() {
    NameThisThread("viwid-ingest");
    // A blocking receive with a timeout instead of zmq::poll + a non-blocking
    // receive until EAGAIN: per wake-up that is one wait in libzmq's mailbox
    // instead of a poll, two event checks and a failed receive (each a
    // system call or two, and a getpid), for the same wake-ups.
    socket_.set(zmq::sockopt::rcvtimeo, static_cast<int>(kReceiveTimeout.count()));
    auto next_monitor = std::chrono::steady_clock::now();
    bool idle = true;  // the last receive timed out
    while (!rt_->stop_ingest.load()) {
      rt_->shared.Beat(Worker::kIngest);
      const auto now = std::chrono::steady_clock::now();
      if (idle || now >= next_monitor) {
        monitor_.Poll();
        next_monitor = now + kMonitorPeriod;
      }
      idle = !ReceiveOne();
    }
  }

 private:
  // Waits up to kReceiveTimeout for one message; false when none came.
  bool ReceiveOne() {
    zmq::message_t msg;
    zmq::recv_result_t got;
    try {
      got = socket_.recv(msg, zmq::recv_flags::none);
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) LOG(ERROR) << "ingest: recv failed: " << e.what();
      return false;
    }
    if (!got) return false;
    const int64_t now = SteadyNowNs();
    if (msg.more()) {
      // One envelope is one single-frame message; discard the rest.
      DrainParts();
      Reject("envelope", "multipart", "a multipart message (expected one frame)");
      return true;
    }
    IngestItem it;
    it.received_steady_ns = now;
    const io::Reason parsed = io::ParseEnvelope(msg.data(), msg.size(), max_bytes_, &it.envelope);
    if (parsed != io::Reason::kOk) {
      Reject("envelope", io::ToString(parsed),
             std::to_string(msg.size()) + " bytes (limit " + std::to_string(max_bytes_) + ")");
      return true;
    }
    it.envelope.DiscardUnknownFields();  // bounded by the size limit anyway; keep it lean
    const io::Validation v = io::ValidateEnvelope(it.envelope);
    const char* kind = io::PayloadKind(it.envelope);
    if (!v.ok()) {
      Reject(kind, io::ToString(v.reason), std::string("field ") + v.field);
      return true;
    }
    // Odometry carries the poses (published at its rate): under a flood, CSI
    // and bearings are shed first (they only get 3/4 of the queue).
    const bool low_priority = !it.envelope.has_odometry();
    if (!rt_->ingest_queue.TryPush(std::move(it), msg.size(), low_priority)) {
      const std::string key = std::string("ingest_queue/") + kind;
      rt_->counters.dropped.Add(key);
      rt_->reject_log.Log("dropped/" + key, "the estimator is behind; input dropped (queue full)");
      return true;
    }
    rt_->counters.received.Add(kind);
    return true;
  }

  void DrainParts() {
    zmq::message_t part;
    try {
      while (socket_.get(zmq::sockopt::rcvmore) != 0) {
        if (!socket_.recv(part, zmq::recv_flags::dontwait)) break;
      }
    } catch (const zmq::error_t& e) {
      // The rest of that message is lost either way; the next recv starts clean.
      if (e.num() != EINTR)
        LOG(ERROR) << "ingest: discarding a multipart message failed: " << e.what();
    }
  }

  void Reject(const std::string& kind, const std::string& reason, const std::string& detail) {
    const std::string key = kind + "/" + reason;
    rt_->counters.rejected.Add(key);
    rt_->reject_log.Log(key, detail);
  }

  Runtime* rt_;
  zmq::socket_t socket_;
  ConnectionMonitor monitor_;  // after socket_: stops monitoring before the socket closes
  const size_t max_bytes_;
};

}  // namespace

void RunIngest(Runtime* rt, zmq::socket_t socket) {
  Ingest ingest(rt, std::move(socket));
  ingest.Run();
  // The socket closes here, on its own thread.
}

}  // namespace viwid::daemon
