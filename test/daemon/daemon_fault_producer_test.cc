// A producer vanishes in the middle of a message, at the two levels where that
// can happen: a process killed with -9 between the frames of a multipart
// message (ZeroMQ API level), and raw connections to the input socket that
// speak ZMTP themselves and stop inside the greeting, inside a frame, or
// between the frames of a multipart message, or send garbage instead of ZMTP.
// The daemon must stay up, never deliver the partial message (neither as
// input nor as a rejected "envelope/multipart"), count the connections that
// ended, and keep taking every message of a healthy producer meanwhile.
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "daemon_harness.h"

namespace viwid::daemon::testing {
namespace {

// A raw stream connection to an ipc:// endpoint (a Unix socket speaking ZMTP).
class RawConnection {
 public:
  explicit RawConnection(const std::string& ipc_endpoint) {
    const std::string path = ipc_endpoint.substr(std::strlen("ipc://"));
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
    if (fd_ >= 0 && ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) Close();
  }
  ~RawConnection() { Close(); }
  bool ok() const { return fd_ >= 0; }
  bool Send(const std::string& bytes) {
    return fd_ >= 0 && ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) ==
                           static_cast<ssize_t>(bytes.size());
  }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
};

// ZMTP 3.0 (RFC 23) as a PUSH peer with the NULL mechanism: the 64-byte
// greeting, then the READY command.
std::string Greeting() {
  std::string g(64, '\0');
  g[0] = '\xff';
  g[9] = '\x7f';
  g[10] = 3;  // version 3.0
  g[11] = 0;
  std::memcpy(&g[12], "NULL", 4);
  return g;
}

std::string Ready() {
  std::string body;
  body += '\x05';
  body += "READY";
  body += '\x0b';
  body += "Socket-Type";
  body += std::string("\0\0\0\x04", 4);
  body += "PUSH";
  std::string cmd;
  cmd += '\x04';  // command, short
  cmd += static_cast<char>(body.size());
  return cmd + body;
}

// One message frame: short (< 256 bytes) or long, with the MORE flag.
std::string Frame(const std::string& body, bool more) {
  std::string f;
  if (body.size() < 256) {
    f += static_cast<char>(more ? 0x01 : 0x00);
    f += static_cast<char>(body.size());
  } else {
    f += static_cast<char>(more ? 0x03 : 0x02);
    for (int i = 7; i >= 0; --i) f += static_cast<char>((body.size() >> (8 * i)) & 0xff);
  }
  return f + body;
}

std::string OdometryBytes(int64_t t_ns) {
  return OdometryAt(t_ns, 0.0, 0.0, 0.0).SerializeAsString();
}

uint64_t Sum(const google::protobuf::Map<std::string, uint64_t>& m) {
  uint64_t n = 0;
  for (const auto& [k, v] : m) n += v;
  return n;
}

TEST(DaemonFaultProducer, ProducersThatVanishMidMessageAreCountedAndOthersKeepBeingServed) {
  DaemonProcess d;
  d.SetConfig("publish { status_interval_s: 0.2 }\n");
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  Subscriber sub(d.context(), d.publish_endpoint(), {"pose", "status"});
  ASSERT_TRUE(WaitForTopic(&sub, "status", std::chrono::seconds(5)));
  Producer healthy(d.context(), d.input_endpoint());
  int64_t t = 1'000'000'000;
  size_t sent = 0;
  std::vector<v1::PoseEstimate> poses;
  // The healthy producer sends a batch of odometry between the faults and
  // every batch must come back as poses.
  auto healthy_batch = [&] {
    std::vector<v1::Envelope> batch;
    for (int i = 0; i < 25; ++i) batch.push_back(OdometryAt(t += 20'000'000, 0.0, 0.0, 0.0));
    sent += batch.size();
    return Replay(&healthy, &sub, batch, 10, &poses, std::chrono::seconds(5));
  };
  ASSERT_TRUE(healthy_batch());

  // 1. A child process with its own ZeroMQ context sends the first frame of a
  //    two-frame message (ZMQ_SNDMORE) and is killed with -9 before the last.
  for (int round = 0; round < 3; ++round) {
    int ready[2];
    ASSERT_EQ(pipe(ready), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(ready[0]);
      zmq::context_t ctx;
      zmq::socket_t push(ctx, zmq::socket_type::push);
      push.connect(d.input_endpoint());
      const std::string first = OdometryBytes(t + 5'000'000);
      push.send(zmq::buffer(first), zmq::send_flags::sndmore);
      if (write(ready[1], "x", 1) != 1) _exit(1);
      pause();  // killed here, mid-message
      _exit(0);
    }
    close(ready[1]);
    char c;
    ASSERT_EQ(read(ready[0], &c, 1), 1);
    close(ready[0]);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // connected meanwhile
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(healthy_batch());
  }

  // 2. Raw ZMTP connections that stop inside the greeting, inside a frame,
  //    and between the frames of a multipart message.
  const std::string envelope = OdometryBytes(t + 5'000'000);
  const std::string large(5000, 'x');  // a long frame, cut after 100 bytes
  const std::vector<std::string> cut_short = {
      Greeting().substr(0, 20),
      Greeting() + Ready() + Frame(envelope, false).substr(0, envelope.size() / 2),
      Greeting() + Ready() + Frame(large, false).substr(0, 100),
      Greeting() + Ready() + Frame(envelope, true) + Frame(envelope, false).substr(0, 5),
  };
  for (const std::string& bytes : cut_short) {
    RawConnection raw(d.input_endpoint());
    ASSERT_TRUE(raw.ok());
    ASSERT_TRUE(raw.Send(bytes));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    raw.Close();
    ASSERT_TRUE(healthy_batch());
  }
  // 3. One that stalls in the middle of a frame and stays connected while the
  //    healthy producer goes on (fair queuing must not wait for it).
  RawConnection stalled(d.input_endpoint());
  ASSERT_TRUE(stalled.ok());
  ASSERT_TRUE(stalled.Send(Greeting() + Ready() + Frame(envelope, true) +
                           Frame(envelope, false).substr(0, 3)));
  ASSERT_TRUE(healthy_batch());
  ASSERT_TRUE(healthy_batch());
  // 4. Not ZMTP at all.
  {
    RawConnection garbage(d.input_endpoint());
    ASSERT_TRUE(garbage.ok());
    ASSERT_TRUE(garbage.Send("GET / HTTP/1.1\r\nHost: viwidd\r\n\r\n" + std::string(64, '\0')));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(healthy_batch());
  stalled.Close();

  // Every healthy message arrived; nothing of the partial ones did.
  EXPECT_EQ(poses.size(), sent);
  const int killed_or_cut = 3 + static_cast<int>(cut_short.size()) + 2;  // + stalled + garbage
  auto s = WaitForStatus(
      &d,
      [&](const v1::Status& st) {
        return MapValue(st.counters(), "input/disconnects") >= static_cast<uint64_t>(killed_or_cut);
      },
      std::chrono::seconds(5));
  ASSERT_TRUE(s.has_value()) << "the daemon died:\n" << d.Log();
  EXPECT_EQ(MapValue(s->received(), "odometry"), sent) << s->DebugString();
  EXPECT_EQ(Sum(s->rejected()), 0u) << s->DebugString();
  EXPECT_EQ(Sum(s->dropped()), 0u) << s->DebugString();
  std::cout << "input/connections_accepted "
            << MapValue(s->counters(), "input/connections_accepted") << ", input/disconnects "
            << MapValue(s->counters(), "input/disconnects") << ", input/handshake_failures "
            << MapValue(s->counters(), "input/handshake_failures") << ", input/producers_connected "
            << MapValue(s->counters(), "input/producers_connected") << std::endl;
  EXPECT_GE(MapValue(s->counters(), "input/disconnects"), static_cast<uint64_t>(killed_or_cut));
  EXPECT_GE(MapValue(s->counters(), "input/handshake_failures"), 1u);  // the garbage
  // Only the healthy producer (and none of the vanished ones) is connected.
  EXPECT_EQ(MapValue(s->counters(), "input/producers_connected"), 1u);
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0) << d.Log();
}

}  // namespace
}  // namespace viwid::daemon::testing
