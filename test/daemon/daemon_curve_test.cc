// CurveZMQ end to end: the real viwidd with a server key and an allowed-clients
// directory, real TCP sockets, and the C++ client library and the `viwid` tool
// as clients. An allowed client gets in and out; a client with an unknown key,
// with the wrong server key or with no key gets nothing in (counters stay) and
// nothing out (bounded waits), and control times out. Plus every refusal to
// start: remote TCP without keys, bad key files, unusable directories.
//
// TCP on 127.0.0.1 is loopback, but keys configured means CURVE on every tcp://
// endpoint, so the loopback sockets here are authenticated exactly like remote
// ones; the input socket is bound on 0.0.0.0 (a remote endpoint) on purpose.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <zmq.hpp>

#include "daemon_harness.h"
#include "tool_runner.h"
#include "viwid/client/control.h"
#include "viwid/client/curve_keys.h"
#include "viwid/client/publisher.h"
#include "viwid/client/subscriber.h"
#include "viwid/io/curve_keys.h"

namespace viwid::daemon::testing {
namespace {

constexpr int64_t kT0 = 1700000000LL * 1000000000LL;
constexpr int64_t kStep = 50LL * 1000000LL;  // 20 Hz odometry

std::string Loopback(int port) { return "tcp://127.0.0.1:" + std::to_string(port); }

// Writes a key pair DIR/NAME.{key,secret}; returns DIR/NAME.
std::string KeyPair(const std::string& dir, const std::string& name) {
  const client::CurveKeyPair pair = client::GenerateCurveKeyPair();
  std::vector<std::string> written;
  std::string error;
  EXPECT_TRUE(
      io::WriteCurveKeyPair(dir, name, pair.public_key, pair.secret_key, false, &written, &error))
      << error;
  return dir + "/" + name;
}

void Copy(const std::string& from, const std::string& to) {
  std::ifstream in(from);
  std::ofstream(to) << in.rdbuf();
  ::chmod(to.c_str(), 0644);
}

uint64_t Rejected(const v1::Status& s, const std::string& k) { return MapValue(s.rejected(), k); }

// A daemon with every endpoint on TCP behind CurveZMQ, its server key pair,
// one allowed client ("base") and one the daemon does not know ("intruder").
class CurveDaemon : public ::testing::Test {
 protected:
  void SetUp() override {
    keys_ = d_.dir() + "/keys";
    clients_dir_ = keys_ + "/clients";
    server_ = KeyPair(keys_, "server");
    base_ = KeyPair(d_.dir() + "/base", "base");
    intruder_ = KeyPair(d_.dir() + "/intruder", "intruder");
    ASSERT_EQ(::mkdir(clients_dir_.c_str(), 0755), 0);
    Copy(base_ + ".key", clients_dir_ + "/base.key");
    input_port_ = FreePort();
    input_ = Loopback(input_port_);
    publish_ = Loopback(FreePort());
    control_ = Loopback(FreePort());
    d_.SetConfig("endpoints { input: \"tcp://0.0.0.0:" + std::to_string(input_port_) +
                 "\" publish: \"" + publish_ + "\" control: \"" + control_ +
                 "\" curve_secret_key_file: \"" + server_ + ".secret\"" +
                 " curve_allowed_clients_dir: \"" + clients_dir_ + "\" }" +
                 " publish { status_interval_s: 0.2 }");
    d_.SetReadyProbe([this] { return Control(Allowed(), 300).Status().ok(); });
    std::string error;
    ASSERT_TRUE(d_.Start(&error)) << error;
  }

  client::SocketOptions Allowed() const { return Keyed(server_, base_); }
  client::SocketOptions Intruder() const { return Keyed(server_, intruder_); }
  client::SocketOptions WrongServerKey() const { return Keyed(intruder_, base_); }
  static client::SocketOptions Keyed(const std::string& server, const std::string& client) {
    client::SocketOptions o;
    o.curve = client::LoadCurveClientKeys(server + ".key", client);
    return o;
  }

  client::ControlClient Control(const client::SocketOptions& s, int timeout_ms) const {
    client::ControlOptions o;
    o.socket = s;
    o.timeout_ms = timeout_ms;
    o.attempts = 1;
    return client::ControlClient(control_, o);
  }
  std::unique_ptr<client::Publisher> Publisher(const client::SocketOptions& s) const {
    client::PublisherOptions o;
    o.socket = s;
    o.socket.linger_ms = 0;
    return std::make_unique<client::Publisher>(input_, o);
  }
  std::unique_ptr<client::Subscriber> Subscriber(const client::SocketOptions& s) const {
    client::SubscriberOptions o;
    o.socket = s;
    return std::make_unique<client::Subscriber>(publish_, client::AllTopics(), o);
  }
  v1::Status StatusNow() {
    auto s = Control(Allowed(), 2000).Status();
    EXPECT_TRUE(s.ok()) << s.error();
    return s.ok() ? *s : v1::Status();
  }
  // Sends n odometry messages starting at sample `first`.
  static void SendOdometry(client::Publisher* p, int first, int n) {
    for (int i = first; i < first + n; ++i) {
      ASSERT_TRUE(p->Send(OdometryAt(kT0 + i * kStep, 0.05 * i, 0.0, 0.0), 0));
    }
  }
  // The same from an outsider: libzmq drops a denied connection's pipe and
  // makes a new one at each retry, so a message may find no pipe to wait in
  // (Send then fails); whatever is queued must never arrive.
  static void TryOdometry(client::Publisher* p, int first, int n) {
    for (int i = first; i < first + n; ++i) {
      static_cast<void>(p->Send(OdometryAt(kT0 + i * kStep, 0.05 * i, 0.0, 0.0), 10));
    }
  }

  DaemonProcess d_;
  std::string keys_, clients_dir_, server_, base_, intruder_;
  int input_port_ = 0;
  std::string input_, publish_, control_;
};

// Waits for the first message, so that the subscription is known to be live.
bool Live(client::Subscriber* sub) { return sub->Receive(5000).has_value(); }

int CountPoses(client::Subscriber* sub, int want, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  int poses = 0;
  while (poses < want && std::chrono::steady_clock::now() < deadline) {
    auto m = sub->Receive(100);
    if (m && m->topic == client::kTopicPose) ++poses;
  }
  return poses;
}

TEST_F(CurveDaemon, AllowedClientPublishesSubscribesAndControls) {
  auto sub = Subscriber(Allowed());
  ASSERT_TRUE(Live(sub.get()));
  auto pub = Publisher(Allowed());
  SendOdometry(pub.get(), 0, 20);
  EXPECT_EQ(CountPoses(sub.get(), 20, 10000), 20);
  const v1::Status s = StatusNow();
  EXPECT_EQ(MapValue(s.received(), "odometry"), 20u);
  EXPECT_GE(MapValue(s.counters(), "auth/allowed"), 3u);  // control, subscriber, publisher
  EXPECT_EQ(Rejected(s, "auth/unknown_key"), 0u);
  EXPECT_EQ(Rejected(s, "auth/handshake_failed"), 0u);

  // The tool's daemon subcommands take the same keys.
  using tool::testing::Viwid;
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(Viwid({"status", "--endpoint", control_, "--server-key", server_ + ".key",
                   "--client-key", base_}),
            0);
  EXPECT_NE(::testing::internal::GetCapturedStdout().find("viwidd"), std::string::npos);
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(Viwid({"map", "--endpoint", control_, "--server-key", server_ + ".key", "--client-key",
                   base_ + ".secret"}),
            0);
  ::testing::internal::GetCapturedStdout();
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(Viwid({"status", "--endpoint", control_, "--timeout-ms", "300"}), 1);
  EXPECT_EQ(Viwid({"status", "--endpoint", control_, "--server-key", server_ + ".key",
                   "--client-key", intruder_, "--timeout-ms", "300"}),
            1);
  EXPECT_EQ(Viwid({"status", "--endpoint", control_, "--server-key", server_ + ".key"}), 2);
  ::testing::internal::GetCapturedStderr();
}

TEST_F(CurveDaemon, UnknownWrongOrMissingKeysGetNothingInAndNothingOut) {
  auto allowed_sub = Subscriber(Allowed());
  ASSERT_TRUE(Live(allowed_sub.get()));

  // Nothing in: three kinds of outsiders try to feed odometry.
  auto intruder_pub = Publisher(Intruder());
  auto wrong_server_pub = Publisher(WrongServerKey());
  auto plain_pub = Publisher(client::SocketOptions());
  TryOdometry(intruder_pub.get(), 0, 20);
  TryOdometry(wrong_server_pub.get(), 0, 20);
  TryOdometry(plain_pub.get(), 0, 20);
  // Nothing out: the same outsiders subscribe.
  auto intruder_sub = Subscriber(Intruder());
  auto plain_sub = Subscriber(client::SocketOptions());

  // The daemon sees and counts the attempts (clients retry every ~100 ms).
  std::optional<v1::Status> s;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    s = StatusNow();
    if (Rejected(*s, "auth/unknown_key") >= 2 && Rejected(*s, "auth/handshake_failed") >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(s);
  EXPECT_GE(Rejected(*s, "auth/unknown_key"), 2u);       // intruder pub + sub
  EXPECT_GE(Rejected(*s, "auth/handshake_failed"), 2u);  // plain and wrong-server-key clients
  EXPECT_EQ(MapValue(s->received(), "odometry"), 0u);    // not one outsider message got in

  // Meanwhile the daemon does publish (an allowed producer drives poses, and
  // status goes out every 0.2 s), yet no outsider receives anything.
  auto allowed_pub = Publisher(Allowed());
  SendOdometry(allowed_pub.get(), 100, 10);
  EXPECT_EQ(CountPoses(allowed_sub.get(), 10, 10000), 10);
  EXPECT_FALSE(intruder_sub->Receive(1000).has_value());
  EXPECT_FALSE(plain_sub->Receive(200).has_value());
  EXPECT_EQ(MapValue(StatusNow().received(), "odometry"), 10u);

  // Control: no reply without an allowed key.
  auto intruder_status = Control(Intruder(), 500).Status();
  EXPECT_FALSE(intruder_status.ok());
  EXPECT_NE(intruder_status.error().find("no reply"), std::string::npos) << intruder_status.error();
  EXPECT_FALSE(Control(client::SocketOptions(), 500).Status().ok());
  EXPECT_FALSE(Control(WrongServerKey(), 500).Status().ok());
  // The denials are in the log, rate limited (one line per reason per 10 s).
  const std::string log = d_.Log();
  EXPECT_NE(log.find("rejected auth/unknown_key"), std::string::npos) << log;
  EXPECT_NE(log.find("rejected auth/handshake_failed"), std::string::npos) << log;
}

TEST_F(CurveDaemon, AllowedClientsAreReReadOnEveryConnection) {
  EXPECT_FALSE(Control(Intruder(), 300).Status().ok());
  Copy(intruder_ + ".key", clients_dir_ + "/intruder.key");
  auto in = Control(Intruder(), 2000).Status();
  EXPECT_TRUE(in.ok()) << in.error();
  ASSERT_EQ(::unlink((clients_dir_ + "/intruder.key").c_str()), 0);
  EXPECT_FALSE(Control(Intruder(), 300).Status().ok());
  // The allowed client is unaffected throughout.
  EXPECT_TRUE(Control(Allowed(), 2000).Status().ok());
}

// A flood of handshakes by clients that know the server key but are not
// allowed, against a directory of many key files: the allowed client still
// gets in, and the daemon still stops. (One directory read per ZAP request
// queued behind the flood took seconds each here; control timed out and
// SIGTERM waited on the ZAP thread for minutes.)
TEST_F(CurveDaemon, AFloodOfUnknownKeysNeitherLocksOutAllowedClientsNorHoldsUpStop) {
  const std::string many = KeyPair(d_.dir() + "/many", "many");
  std::string key, error;
  ASSERT_TRUE(io::ReadCurveKeyFile(many + ".key", io::KeyFileKind::kPublic, &key, &error));
  for (int i = 0; i < 2000; ++i) {
    const std::string p = clients_dir_ + "/many" + std::to_string(i) + ".key";
    std::ofstream(p) << key << "\n";
    ::chmod(p.c_str(), 0644);
  }
  const client::CurveClientKeys intruder = Intruder().curve.value();
  zmq::context_t ctx;
  std::vector<zmq::socket_t> flood;
  for (int i = 0; i < 60; ++i) {
    zmq::socket_t s(ctx, zmq::socket_type::push);
    s.set(zmq::sockopt::linger, 0);
    s.set(zmq::sockopt::reconnect_ivl, 10);  // retry at once after each denial
    s.set(zmq::sockopt::curve_serverkey, intruder.server_public);
    s.set(zmq::sockopt::curve_publickey, intruder.client_public);
    s.set(zmq::sockopt::curve_secretkey, intruder.client_secret);
    s.connect(i % 2 == 0 ? input_ : control_);
    flood.push_back(std::move(s));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));

  auto in = Control(Allowed(), 3000).Status();
  EXPECT_TRUE(in.ok()) << in.error();
  if (in.ok()) {
    EXPECT_GE(Rejected(*in, "auth/unknown_key"), 60u);
    EXPECT_EQ(MapValue(in->received(), "odometry"), 0u);
  }
  // SIGTERM while the flood goes on: a clean exit in the daemon's budget.
  EXPECT_EQ(d_.Terminate(std::chrono::seconds(10)), 0) << d_.Log();
}

}  // namespace
}  // namespace viwid::daemon::testing
