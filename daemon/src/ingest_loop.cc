#include "ingest_loop.h"

#include <glog/logging.h>

#include "viwid/io/validate.h"

namespace viwid::daemon {

namespace {

constexpr auto kPollTimeout = std::chrono::milliseconds(100);
// Messages handled per poll wake-up before the stop flag is looked at again.
constexpr int kBatch = 256;

class Ingest {
 public:
  Ingest(Runtime* rt, zmq::socket_t socket)
      : rt_(rt),
        socket_(std::move(socket)),
        max_bytes_(rt->config.limits().max_message_bytes()) {}

  void Run() {
    while (!rt_->stop_ingest.load()) {
      rt_->shared.Beat(Worker::kIngest);
      zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
      try {
        zmq::poll(&item, 1, kPollTimeout);
      } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) continue;
        LOG(ERROR) << "ingest: poll failed: " << e.what();
        continue;
      }
      if ((item.revents & ZMQ_POLLIN) == 0) continue;
      for (int i = 0; i < kBatch && !rt_->stop_ingest.load(); ++i) {
        if (!ReceiveOne()) break;
      }
    }
  }

 private:
  // false when nothing is waiting.
  bool ReceiveOne() {
    zmq::message_t msg;
    zmq::recv_result_t got;
    try {
      got = socket_.recv(msg, zmq::recv_flags::dontwait);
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
    const io::Reason parsed =
        io::ParseEnvelope(msg.data(), msg.size(), max_bytes_, &it.envelope);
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
    while (socket_.get(zmq::sockopt::rcvmore) != 0) {
      if (!socket_.recv(part, zmq::recv_flags::dontwait)) break;
    }
  }

  void Reject(const std::string& kind, const std::string& reason, const std::string& detail) {
    const std::string key = kind + "/" + reason;
    rt_->counters.rejected.Add(key);
    rt_->reject_log.Log(key, detail);
  }

  Runtime* rt_;
  zmq::socket_t socket_;
  const size_t max_bytes_;
};

}  // namespace

void RunIngest(Runtime* rt, zmq::socket_t socket) {
  Ingest ingest(rt, std::move(socket));
  ingest.Run();
  // The socket closes here, on its own thread.
}

}  // namespace viwid::daemon
