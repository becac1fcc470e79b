#include "viwid/client/publisher.h"

#include <zmq.hpp>

#include "socket_util.h"

namespace viwid::client {

class Publisher::Impl {
 public:
  Impl(const std::string& endpoint, const PublisherOptions& options)
      : context_(1), socket_(context_, zmq::socket_type::push) {
    detail::ConfigureSocket(socket_, options.socket);
    socket_.set(zmq::sockopt::sndhwm, options.send_hwm);
    detail::Connect(socket_, endpoint);
  }

  bool SendBytes(const std::string& bytes, int timeout_ms) {
    // The timeout is applied per call; setting a socket option is cheap and
    // keeps the blocking/non-blocking choice with the caller.
    if (timeout_ms != current_timeout_ms_) {
      socket_.set(zmq::sockopt::sndtimeo, timeout_ms < 0 ? -1 : timeout_ms);
      current_timeout_ms_ = timeout_ms;
    }
    zmq::message_t msg(bytes.data(), bytes.size());
    const auto sent = socket_.send(msg, zmq::send_flags::none);
    if (!sent) return false;
    ++sent_;
    return true;
  }

  uint64_t sent() const { return sent_; }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
  int current_timeout_ms_ = -1;
  uint64_t sent_ = 0;
};

Publisher::Publisher(const std::string& endpoint, const PublisherOptions& options)
    : impl_(std::make_unique<Impl>(endpoint, options)) {}
Publisher::~Publisher() = default;

bool Publisher::Send(const v1::Envelope& envelope, int timeout_ms) {
  return impl_->SendBytes(envelope.SerializeAsString(), timeout_ms);
}

bool Publisher::SendOdometry(const v1::Odometry& odometry, int timeout_ms) {
  v1::Envelope e;
  *e.mutable_odometry() = odometry;
  return Send(e, timeout_ms);
}

bool Publisher::SendCsi(const v1::CsiPacket& packet, int timeout_ms) {
  v1::Envelope e;
  *e.mutable_csi() = packet;
  return Send(e, timeout_ms);
}

bool Publisher::SendBearing(const v1::Bearing& bearing, int timeout_ms) {
  v1::Envelope e;
  *e.mutable_bearing() = bearing;
  return Send(e, timeout_ms);
}

bool Publisher::SendBytes(const std::string& bytes, int timeout_ms) {
  return impl_->SendBytes(bytes, timeout_ms);
}

uint64_t Publisher::sent() const { return impl_->sent(); }

}  // namespace viwid::client
