// `viwid nexmon`, the live bridge, as it runs on a robot: the real `viwid`
// binary receives nexmon_csi frames over loopback UDP (one per core, CSI
// synthesized for a known geometry, with malformed frames and lost cores
// mixed in) and pushes the assembled CsiPackets into a real viwidd, whose
// frontend's bearings (the "bearing" topic) are checked against the geometry.
// SIGTERM stops the bridge with exit status 0 and its counts printed.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include "daemon_harness.h"
#include "nexmon_test_frames.h"

namespace viwid::tool {
namespace {

using Clock = std::chrono::steady_clock;
using testing::ByteVec;
using testing::NexmonScene;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The bridge as its own process, output to a file.
class BridgeProcess {
 public:
  BridgeProcess(const std::vector<std::string>& args, const std::string& log) : log_(log) {
    // Everything allocated before fork: the child of this multi-threaded
    // process (ZeroMQ's threads) only opens, dups and execs.
    std::vector<std::string> a = args;
    a.insert(a.begin(), VIWID_TOOL_PATH);
    std::vector<char*> argv;
    for (std::string& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      execv(VIWID_TOOL_PATH, argv.data());
      _exit(127);
    }
  }
  ~BridgeProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  // The UDP port from "listening on 127.0.0.1:PORT", 0 if it does not come.
  int WaitForPort(std::chrono::seconds timeout) const {
    static const std::regex re(R"(listening on 127\.0\.0\.1:([0-9]+))");
    for (const auto end = Clock::now() + timeout; Clock::now() < end;) {
      std::smatch m;
      const std::string out = ReadAll(log_);
      if (std::regex_search(out, m, re)) return std::stoi(m[1]);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return 0;
  }
  // SIGTERM, then the exit status (-1 if it does not exit within 5 s).
  int Terminate() {
    kill(pid_, SIGTERM);
    for (int i = 0; i < 500; ++i) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }
  std::string Output() const { return ReadAll(log_); }

 private:
  std::string log_;
  pid_t pid_ = -1;
};

int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double Yaw(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.linear();
  return std::atan2(r(1, 0), r(0, 0));
}

TEST(NexmonBridge, LiveFramesOverUdpBecomeBearingsOfTheGeometryInARealDaemon) {
  daemon::testing::DaemonProcess d;
  std::string error;
  std::unique_ptr<daemon::testing::Subscriber> sub =
      daemon::testing::StartSubscribed(&d,
                                       "array { layout: SQUARE_19MM }\n"  // the scene's array
                                       "publish { publish_bearings: true }\n",
                                       {"bearing"}, &error);
  ASSERT_TRUE(sub) << error;
  BridgeProcess bridge({"nexmon", "--listen", "127.0.0.1:0", "--endpoint", d.input_endpoint(),
                        "--cores", "0xf", "--stats-interval", "0.5"},
                       d.dir() + "/bridge.log");
  const int port = bridge.WaitForPort(std::chrono::seconds(10));
  ASSERT_GT(port, 0) << bridge.Output();

  const int udp = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(udp, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  auto send = [&](const ByteVec& b) {
    ASSERT_EQ(::sendto(udp, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to),
                       sizeof(to)),
              static_cast<ssize_t>(b.size()));
  };
  daemon::testing::Producer odometry(d.context(), d.input_endpoint());

  // 3 s of the robot's circle, 50 packets per second per AP, the odometry
  // (perfect: the array's own pose, body = array) beside it on the same clock.
  NexmonScene scene(80, 11);
  const int64_t start_ns = WallNs();
  const auto start = Clock::now();
  std::map<std::string, size_t> ap_of_mac;
  size_t packets_sent = 0, malformed_sent = 0, lost_core = 0;
  std::vector<v1::Bearing> bearings;
  // What has been published, and what comes within `wait` (the 1 Hz status
  // keeps coming, so the wait is a deadline, not an idle time).
  auto drain = [&](std::chrono::milliseconds wait) {
    const auto deadline = Clock::now() + wait;
    for (;;) {
      const auto left = std::max(std::chrono::milliseconds(0),
                                 std::chrono::duration_cast<std::chrono::milliseconds>(
                                     deadline - Clock::now()));
      const auto m = sub->Receive(left);
      if (!m) return;
      if (m->first != "bearing") continue;
      v1::Bearing b;
      ASSERT_TRUE(b.ParseFromString(m->second));
      bearings.push_back(b);
    }
  };
  for (int i = 0; i < 150; ++i) {
    std::this_thread::sleep_until(start + std::chrono::milliseconds(20 * i));
    const int64_t now = WallNs();
    const double s = static_cast<double>(now - start_ns) / 1e9;
    const Eigen::Isometry3d pose = scene.PoseAt(s);
    ASSERT_TRUE(odometry.Send(daemon::testing::OdometryAt(now, pose.translation().x(),
                                                          pose.translation().y(), Yaw(pose))));
    for (size_t ap = 0; ap < scene.num_aps(); ++ap) {
      ap_of_mac[scene.MacString(ap)] = ap;
      testing::FrameHeader h;
      h.mac = scene.Mac(ap);
      h.sequence_control = static_cast<uint16_t>((i & 0xfff) << 4);
      std::vector<ByteVec> frames = testing::PacketFrames(scene.Packet(ap, s), NexmonChip::kBcm4366c0, h, 80);
      if (i % 25 == 7 && ap == 1) {
        frames.erase(frames.begin() + 2);  // core 2 lost on the way
        ++lost_core;
      } else {
        ++packets_sent;
      }
      for (const ByteVec& f : frames) send(f);
    }
    if (i % 30 == 3) {  // junk between the frames: short, wrong magic, cut
      ByteVec junk = testing::PacketFrames(scene.Packet(0, s), NexmonChip::kBcm4366c0, {}, 80)[0];
      send(ByteVec(junk.begin(), junk.begin() + 10));
      ByteVec magic = junk;
      magic[1] = 0x22;
      send(magic);
      send(ByteVec(junk.begin(), junk.end() - 4));
      malformed_sent += 3;
    }
    drain(std::chrono::milliseconds(0));
  }
  drain(std::chrono::milliseconds(1500));
  ::close(udp);

  // The daemon took every assembled packet and refused none.
  const std::optional<v1::Status> status = daemon::testing::WaitForStatus(
      &d,
      [&](const v1::Status& st) {
        return daemon::testing::MapValue(st.received(), "csi") >= packets_sent;
      },
      std::chrono::seconds(5));
  ASSERT_TRUE(status);
  EXPECT_EQ(daemon::testing::MapValue(status->received(), "csi"), packets_sent);
  for (const auto& [key, n] : status->rejected()) {
    EXPECT_NE(key.rfind("csi/", 0), 0u) << key << " " << n;
  }

  // Bearings of every AP, within 3 degrees of the geometry at the median.
  std::vector<double> err;
  std::map<std::string, int> per_ap;
  for (const v1::Bearing& b : bearings) {
    ASSERT_EQ(ap_of_mac.count(b.ap_mac()), 1u) << b.ap_mac();
    ++per_ap[b.ap_mac()];
    const double s = static_cast<double>(b.timestamp_ns() - start_ns) / 1e9;
    const double truth = scene.TrueAzimuth(ap_of_mac[b.ap_mac()], s);
    err.push_back(std::abs(csi::WrapAngle(b.azimuth_rad() - truth)) * 180.0 / csi::kPi);
  }
  ASSERT_GE(err.size(), 60u);
  EXPECT_EQ(per_ap.size(), 3u);
  std::sort(err.begin(), err.end());
  const double median = err[err.size() / 2], p90 = err[err.size() * 9 / 10];
  std::printf("[ nexmon bridge ] %zu bearings from a live viwidd, error median %.2f deg, p90 %.2f "
              "deg\n",
              err.size(), median, p90);
  EXPECT_LE(median, 3.0);
  EXPECT_LE(p90, 10.0);

  // Stopped by SIGTERM: exit 0, every malformed frame and lost core counted.
  EXPECT_EQ(bridge.Terminate(), 0) << bridge.Output();
  const std::string out = bridge.Output();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      out, m,
      std::regex(R"(stopped: frames ([0-9]+), packets ([0-9]+), malformed ([0-9]+) \(too_short ([0-9]+), bad_magic ([0-9]+), wrong_length ([0-9]+)\), incomplete packets ([0-9]+), sent ([0-9]+), not sent 0)")))
      << out;
  EXPECT_EQ(std::stoul(m[2]), packets_sent);
  EXPECT_EQ(std::stoul(m[3]), malformed_sent);
  EXPECT_EQ(std::stoul(m[4]), malformed_sent / 3);
  EXPECT_EQ(std::stoul(m[7]), lost_core);
  EXPECT_EQ(std::stoul(m[8]), packets_sent);
  // The periodic counts came too (every 0.5 s of a 3 s run).
  EXPECT_NE(out.find("viwid nexmon: frames "), std::string::npos) << out;
}

TEST(NexmonBridge, ABadListenAddressIsAClearError) {
  const std::string log = ::testing::TempDir() + "/viwid_nexmon_bad_listen.log";
  BridgeProcess bridge({"nexmon", "--listen", "nowhere", "--endpoint", "ipc:///nonexistent/in"},
                       log);
  for (int i = 0; i < 500 && bridge.Output().find("HOST:PORT") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_NE(bridge.Output().find("'nowhere' is not HOST:PORT"), std::string::npos)
      << bridge.Output();
  std::remove(log.c_str());
}

}  // namespace
}  // namespace viwid::tool
