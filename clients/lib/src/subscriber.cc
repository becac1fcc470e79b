#include "viwid/client/subscriber.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <set>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "socket_util.h"

namespace viwid::client {

std::vector<std::string> AllTopics() {
  return {kTopicPose, kTopicMapToOdom, kTopicApMap, kTopicStatus, kTopicBearing};
}

namespace {

// Parses the payload as the topic's message type. False: malformed.
bool ParseByTopic(Published* out) {
  auto parse = [out](auto message) {
    if (!message.ParseFromString(out->payload)) return false;
    out->value = std::move(message);
    return true;
  };
  if (out->topic == kTopicPose) return parse(v1::PoseEstimate());
  if (out->topic == kTopicMapToOdom) return parse(v1::MapToOdom());
  if (out->topic == kTopicApMap) return parse(v1::ApMap());
  if (out->topic == kTopicStatus) return parse(v1::Status());
  if (out->topic == kTopicBearing) return parse(v1::Bearing());
  out->value = std::monostate();  // a topic of a newer daemon: kept raw
  return true;
}

}  // namespace

class Subscriber::Impl {
 public:
  Impl(const std::string& endpoint, const std::vector<std::string>& topics,
       const SubscriberOptions& options)
      : context_(1),
        socket_(context_, zmq::socket_type::sub),
        topics_(topics.begin(), topics.end()) {
    detail::ConfigureSocket(socket_, options.socket);
    socket_.set(zmq::sockopt::rcvhwm, options.receive_hwm);
    for (const std::string& t : topics) socket_.set(zmq::sockopt::subscribe, t);
    detail::Connect(socket_, endpoint);
  }

  std::optional<Published> Receive(int timeout_ms) {
    // One deadline for the whole call: skipped messages must not restart the
    // wait, or a steady stream of them would keep Receive from returning.
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(std::max(timeout_ms, 0));
    for (bool first = true;; first = false) {
      std::chrono::milliseconds wait(-1);
      if (timeout_ms >= 0) {
        wait = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (wait.count() <= 0) {
          if (!first) return std::nullopt;
          wait = std::chrono::milliseconds(0);
        }
      }
      zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
      try {
        if (zmq::poll(&item, 1, wait) == 0) return std::nullopt;
      } catch (const zmq::error_t& e) {
        // A signal (e.g. SIGINT to stop a recorder) interrupts the wait: report
        // "nothing yet" so the caller can look at its stop flag.
        if (e.num() == EINTR) return std::nullopt;
        throw;
      }
      std::vector<zmq::message_t> frames;
      zmq::recv_result_t n;
      try {
        n = zmq::recv_multipart(socket_, std::back_inserter(frames), zmq::recv_flags::dontwait);
      } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) return std::nullopt;
        throw;
      }
      if (!n) continue;
      if (frames.size() != 2) {
        ++malformed_;
        continue;
      }
      Published p;
      p.topic = frames[0].to_string();
      // ZeroMQ subscriptions match by prefix ("pose" also lets "poses"
      // through): only the exact topics asked for are returned.
      if (topics_.count(p.topic) == 0) continue;
      p.payload = frames[1].to_string();
      if (!ParseByTopic(&p)) {
        ++malformed_;
        continue;
      }
      ++received_;
      return p;
    }
  }

  uint64_t received() const { return received_; }
  uint64_t malformed() const { return malformed_; }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
  std::set<std::string> topics_;  // subscribed, exactly
  uint64_t received_ = 0;
  uint64_t malformed_ = 0;
};

Subscriber::Subscriber(const std::string& endpoint, const std::vector<std::string>& topics,
                       const SubscriberOptions& options)
    : impl_(std::make_unique<Impl>(endpoint, topics, options)) {}
Subscriber::~Subscriber() = default;

std::optional<Published> Subscriber::Receive(int timeout_ms) { return impl_->Receive(timeout_ms); }
uint64_t Subscriber::received() const { return impl_->received(); }
uint64_t Subscriber::malformed() const { return impl_->malformed(); }

}  // namespace viwid::client
