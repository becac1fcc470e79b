#include "viwid/client/control.h"

#include <cerrno>
#include <chrono>
#include <random>
#include <zmq.hpp>

#include "socket_util.h"

namespace viwid::client {

class ControlClient::Impl {
 public:
  Impl(const std::string& endpoint, const ControlOptions& options)
      : endpoint_(endpoint), options_(options), context_(1) {
    // Request ids start at a random point so that two clients' ids (and a
    // client restarted quickly) are unlikely to collide in daemon logs.
    next_id_ = std::random_device{}() | 1u;
    Reconnect();
  }

  Result<v1::Reply> Call(v1::Request request) {
    request.set_request_id(next_id_++);
    const std::string bytes = request.SerializeAsString();
    const int attempts = options_.attempts < 1 ? 1 : options_.attempts;
    for (int attempt = 0; attempt < attempts; ++attempt) {
      if (!socket_) Reconnect();
      zmq::message_t out(bytes.data(), bytes.size());
      if (!socket_->send(out, zmq::send_flags::none)) {  // waits at most sndtimeo
        socket_.reset();
        continue;
      }
      const auto deadline =
          std::chrono::steady_clock::now() + std::chrono::milliseconds(options_.timeout_ms);
      for (;;) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) break;
        zmq::pollitem_t item{socket_->handle(), 0, ZMQ_POLLIN, 0};
        try {
          if (zmq::poll(&item, 1, left) == 0) break;
        } catch (const zmq::error_t& e) {
          if (e.num() == EINTR) continue;  // a signal; the deadline still holds
          throw;
        }
        zmq::message_t in;
        if (!socket_->recv(in, zmq::recv_flags::dontwait)) continue;
        v1::Reply reply;
        if (!reply.ParseFromArray(in.data(), static_cast<int>(in.size()))) {
          socket_.reset();
          return Result<v1::Reply>::Error("control reply from " + endpoint_ +
                                          " is not a viwid.v1.Reply");
        }
        if (reply.request_id() != request.request_id()) {
          // A REQ socket delivers only the reply to its own last request, so
          // this is a daemon bug; the socket is in a sane state, wait on.
          continue;
        }
        return Result<v1::Reply>::Ok(std::move(reply));
      }
      // Lazy pirate: a REQ socket that sent and got no reply cannot send
      // again; throw it away (linger 0 drops the pending request).
      socket_.reset();
    }
    return Result<v1::Reply>::Error("no reply from daemon at " + endpoint_ + " after " +
                                    std::to_string(attempts) + " attempt(s) of " +
                                    std::to_string(options_.timeout_ms) + " ms");
  }

  const std::string& endpoint() const { return endpoint_; }

 private:
  void Reconnect() {
    socket_ = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::req);
    SocketOptions so = options_.socket;
    so.linger_ms = 0;  // an abandoned request must not keep the process alive
    detail::ConfigureSocket(*socket_, so);
    socket_->set(zmq::sockopt::sndtimeo, options_.timeout_ms);
    detail::Connect(*socket_, endpoint_);
  }

  std::string endpoint_;
  ControlOptions options_;
  zmq::context_t context_;
  std::unique_ptr<zmq::socket_t> socket_;
  uint64_t next_id_ = 1;
};

ControlClient::ControlClient(const std::string& endpoint, const ControlOptions& options)
    : impl_(std::make_unique<Impl>(endpoint, options)) {}
ControlClient::~ControlClient() = default;

Result<v1::Reply> ControlClient::Call(v1::Request request) { return impl_->Call(request); }

namespace {

// A reply that came but says ok = false becomes an error with its reason.
template <typename T, typename Get>
Result<T> Unwrap(const Result<v1::Reply>& r, Get get) {
  if (!r) return Result<T>::Error(r.error());
  if (!r->ok()) {
    return Result<T>::Error("daemon refused: " +
                            (r->error().empty() ? std::string("(no reason given)") : r->error()));
  }
  return Result<T>::Ok(get(r.value()));
}

}  // namespace

Result<v1::Status> ControlClient::Status() {
  v1::Request q;
  q.mutable_status();
  return Unwrap<v1::Status>(Call(q), [](const v1::Reply& r) { return r.status(); });
}

Result<v1::ApMap> ControlClient::GetMap() {
  v1::Request q;
  q.mutable_get_map();
  return Unwrap<v1::ApMap>(Call(q), [](const v1::Reply& r) { return r.map(); });
}

Result<std::string> ControlClient::SaveMap(const std::string& path) {
  v1::Request q;
  q.mutable_save_map()->set_path(path);
  return Unwrap<std::string>(Call(q), [](const v1::Reply& r) { return r.path(); });
}

Result<std::string> ControlClient::LoadMap(const std::string& path) {
  v1::Request q;
  q.mutable_load_map()->set_path(path);
  return Unwrap<std::string>(Call(q), [](const v1::Reply& r) { return r.path(); });
}

Result<bool> ControlClient::Reset(bool keep_map) {
  v1::Request q;
  q.mutable_reset()->set_keep_map(keep_map);
  return Unwrap<bool>(Call(q), [](const v1::Reply&) { return true; });
}

const std::string& ControlClient::endpoint() const { return impl_->endpoint(); }

}  // namespace viwid::client
