// The C++ client library against plain ZeroMQ peers on ipc endpoints in a
// temporary directory (no daemon): what the Subscriber skips and returns,
// that its timeout holds under a stream of junk, and the ControlClient's
// answers to a missing, a garbling and a good server.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "viwid/client/control.h"
#include "viwid/client/subscriber.h"

namespace viwid::client {
namespace {

using std::chrono::milliseconds;

// A fresh ipc endpoint per test.
std::string Endpoint(const std::string& name) {
  static int counter = 0;
  return "ipc://" + ::testing::TempDir() + "/viwid-client-" + std::to_string(::getpid()) + "-" +
         std::to_string(++counter) + "-" + name + ".sock";
}

// A PUB socket that sends `send` every few ms on its own thread until
// stopped (or, at the latest, after `max_s` seconds).
class Publishing {
 public:
  template <typename Send>
  Publishing(const std::string& endpoint, Send send, double max_s = 10.0)
      : socket_(context_, zmq::socket_type::pub) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.bind(endpoint);
    thread_ = std::thread([this, send, max_s] {
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(max_s);
      for (int i = 0; !stop_ && std::chrono::steady_clock::now() < end; ++i) {
        send(socket_, i);
        std::this_thread::sleep_for(milliseconds(5));
      }
      done_ = true;
    });
  }
  ~Publishing() {
    stop_ = true;
    thread_.join();
  }
  bool done() const { return done_; }

 private:
  zmq::context_t context_{1};
  zmq::socket_t socket_;
  std::atomic<bool> stop_{false}, done_{false};
  std::thread thread_;
};

void SendFrames(zmq::socket_t& s, const std::string& topic, const std::string& payload) {
  s.send(zmq::buffer(topic), zmq::send_flags::sndmore);
  s.send(zmq::buffer(payload), zmq::send_flags::none);
}

std::string PoseBytes(int64_t t_ns) {
  v1::PoseEstimate p;
  p.set_timestamp_ns(t_ns);
  return p.SerializeAsString();
}

TEST(Subscriber, ReturnsOnlyWellFormedMessagesOfExactlyTheSubscribedTopics) {
  const std::string ep = Endpoint("pub");
  Publishing pub(ep, [](zmq::socket_t& s, int i) {
    s.send(zmq::buffer(std::string("pose")), zmq::send_flags::none);  // one frame only
    SendFrames(s, "pose",
               std::string("\x0a\x05"
                           "ab",
                           4));            // a field cut short
    SendFrames(s, "poses", PoseBytes(7));  // shares the prefix "pose"
    SendFrames(s, "status", "");           // not subscribed at all
    SendFrames(s, "pose", PoseBytes(1000 + i));
  });
  Subscriber sub(ep, {kTopicPose});
  int poses = 0;
  for (int k = 0; k < 400 && poses < 5; ++k) {
    const std::optional<Published> m = sub.Receive(50);
    if (!m) continue;
    ASSERT_EQ(m->topic, kTopicPose);
    const auto* pose = std::get_if<v1::PoseEstimate>(&m->value);
    ASSERT_NE(pose, nullptr);
    EXPECT_GE(pose->timestamp_ns(), 1000);
    ++poses;
  }
  EXPECT_EQ(poses, 5);
  EXPECT_EQ(sub.received(), 5u);
  EXPECT_GE(sub.malformed(), 2u);  // the one-frame and the unparsable message, at least once
}

TEST(Subscriber, TheTimeoutHoldsWhileMalformedMessagesKeepComing) {
  const std::string ep = Endpoint("junk");
  // 100 one-frame messages every 5 ms for up to 10 s: never a valid one,
  // and never a pause near the 200 ms timeout.
  Publishing pub(ep, [](zmq::socket_t& s, int) {
    for (int k = 0; k < 100; ++k) s.send(zmq::buffer(std::string("pose")), zmq::send_flags::none);
  });
  Subscriber sub(ep, {kTopicPose});
  std::optional<Published> m;
  // Each call must come back empty-handed while the junk still flows.
  for (int k = 0; k < 50 && sub.malformed() == 0; ++k) m = sub.Receive(200);
  EXPECT_FALSE(m);
  EXPECT_GT(sub.malformed(), 0u);
  EXPECT_FALSE(sub.Receive(200));
  EXPECT_FALSE(pub.done()) << "Receive(200) waited until the publisher stopped";
}

TEST(ControlClient, NoServerIsAnErrorAfterTheAttempts) {
  ControlOptions o;
  o.timeout_ms = 50;
  o.attempts = 2;
  ControlClient c(Endpoint("nobody"), o);
  const Result<v1::Reply> r = c.Call(v1::Request());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("after 2 attempt(s)"), std::string::npos) << r.error();
  EXPECT_FALSE(c.Status());
}

// A REP server answering each request with `answer(request)` (on its thread).
class Server {
 public:
  template <typename Answer>
  Server(const std::string& endpoint, Answer answer, int requests)
      : socket_(context_, zmq::socket_type::rep) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::rcvtimeo, 5000);
    socket_.bind(endpoint);
    thread_ = std::thread([this, answer, requests] {
      for (int i = 0; i < requests; ++i) {
        zmq::message_t in;
        if (!socket_.recv(in)) return;
        v1::Request q;
        q.ParseFromArray(in.data(), static_cast<int>(in.size()));
        const std::string out = answer(q);
        socket_.send(zmq::buffer(out), zmq::send_flags::none);
      }
    });
  }
  ~Server() { thread_.join(); }

 private:
  zmq::context_t context_{1};
  zmq::socket_t socket_;
  std::thread thread_;
};

TEST(ControlClient, AGarbledReplyIsAnErrorAndARefusalCarriesItsReason) {
  const std::string ep = Endpoint("rep");
  Server server(
      ep,
      [](const v1::Request& q) -> std::string {
        if (q.has_status())
          return std::string(
              "\x0a\x05"
              "ab",
              4);  // a field cut short
        v1::Reply r;
        r.set_request_id(q.request_id());
        r.set_ok(false);
        r.set_error("no map file there");
        return r.SerializeAsString();
      },
      2);
  ControlOptions o;
  o.timeout_ms = 3000;
  o.attempts = 1;
  ControlClient c(ep, o);
  const Result<v1::Status> s = c.Status();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().find("is not a viwid.v1.Reply"), std::string::npos) << s.error();
  const Result<std::string> l = c.LoadMap("/nowhere.map");  // a new socket after the garbage
  ASSERT_FALSE(l);
  EXPECT_NE(l.error().find("no map file there"), std::string::npos) << l.error();
}

TEST(ControlClient, AGoodReplyComesBackWithItsStatus) {
  const std::string ep = Endpoint("ok");
  Server server(
      ep,
      [](const v1::Request& q) {
        v1::Reply r;
        r.set_request_id(q.request_id());
        r.set_ok(true);
        r.mutable_status()->set_version("test-version");
        return r.SerializeAsString();
      },
      1);
  ControlClient c(ep);
  const Result<v1::Status> s = c.Status();
  ASSERT_TRUE(s) << s.error();
  EXPECT_EQ(s->version(), "test-version");
}

}  // namespace
}  // namespace viwid::client
