// `viwid view`'s store (bounded, decimated, JSON the page can parse) and its
// HTTP server (limits, refusals) in process, over real TCP on loopback.
#include "viwid/tool/view_state.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "raw_http.h"
#include "viwid/tool/view_http.h"

namespace viwid::tool {
namespace {

using testing::ConnectLoopback;
using testing::ReadFor;

v1::PoseEstimate PoseAt(int64_t t_ns, double x, double y) {
  v1::PoseEstimate p;
  p.set_timestamp_ns(t_ns);
  p.mutable_pose()->mutable_position()->set_x(x);
  p.mutable_pose()->mutable_position()->set_y(y);
  p.mutable_pose()->mutable_orientation()->set_w(1);
  *p.mutable_odometry() = p.pose();
  return p;
}

bool IsJson(const std::string& text) {
  google::protobuf::Value v;
  return google::protobuf::util::JsonStringToMessage(text, &v).ok();
}

TEST(ViewTrack, StandingStillAt100HzKeepsOnePointPerSecond) {
  ViewLimits limits;
  ViewTrack track(limits);
  for (int i = 0; i < 1000; ++i) track.Add(i * 10'000'000LL, 1.0, 2.0, 0.0);  // 10 s
  EXPECT_EQ(track.points().size(), 10u);
}

TEST(ViewTrack, HoursOfMotionStayWithinTheCapWithTheRecentPartWhole) {
  ViewLimits limits;
  limits.max_track_points = 1000;
  ViewTrack track(limits);
  // 1 m/s for 3 h at 100 Hz: a point every 5 cm, 216000 of them kept before thinning.
  const int n = 100 * 3600 * 3;
  for (int i = 0; i < n; ++i) track.Add(i * 10'000'000LL, i * 0.01, 0.0, 0.0);
  EXPECT_LE(track.points().size(), 1000u);
  EXPECT_GE(track.points().size(), 500u);
  // Still spans the whole run, and the newest points are 5 cm apart.
  EXPECT_EQ(track.points().front().t_ns, 0);
  const auto& p = track.points();
  EXPECT_NEAR(p[p.size() - 1].x - p[p.size() - 2].x, 0.05, 1e-9);
  EXPECT_GT(p.back().x, 0.01 * (n - 10));
}

TEST(ViewState, UpdatesCarryOnlyWhatIsNewAndNothingWhenNothingChanged) {
  ViewState s(ViewState::Mode::kLive, {});
  s.OnPose(PoseAt(0, 0, 0));
  s.OnPose(PoseAt(100'000'000, 1, 0));
  const std::string first = s.UpdateJson();
  ASSERT_TRUE(IsJson(first)) << first;
  EXPECT_NE(first.find("[2,"), std::string::npos);
  EXPECT_EQ(s.UpdateJson(), "");
  s.OnPose(PoseAt(200'000'000, 2, 0));
  const std::string second = s.UpdateJson();
  EXPECT_EQ(second.find("[1,"), std::string::npos) << second;
  EXPECT_NE(second.find("[3,"), std::string::npos) << second;
  EXPECT_EQ(s.poses_received(), 3u);
}

TEST(ViewState, HostileApIdsAndNonFiniteValuesStillMakeOneLineOfValidJson) {
  ViewState s(ViewState::Mode::kRecording, {});
  s.OnPose(PoseAt(0, 0, 0));
  v1::ApMap map;
  v1::ApEstimate* ap = map.add_aps();
  ap->set_ap_mac("a\"b\\c\nd\x01</script>");
  ap->mutable_position()->set_x(std::nan(""));
  for (int i = 0; i < 9; ++i) ap->add_covariance(i == 0 ? INFINITY : 0.1);
  s.OnApMap(map);
  v1::Bearing b;
  b.set_timestamp_ns(1);
  b.set_ap_mac("x\ny");
  b.set_azimuth_rad(0.5);
  s.OnBearing(b);
  const std::string snap = s.SnapshotJson();
  EXPECT_TRUE(IsJson(snap)) << snap;
  // One SSE data line: no raw newline may reach the stream.
  EXPECT_EQ(snap.find('\n'), std::string::npos);
  EXPECT_EQ(s.rays_kept(), 1u);
}

TEST(ViewState, LiveKeepsTheLatestMapARecordingItsHistory) {
  ViewState live(ViewState::Mode::kLive, {});
  ViewState rec(ViewState::Mode::kRecording, {});
  for (int i = 0; i < 10; ++i) {
    v1::ApMap m;
    m.set_timestamp_ns(i * 1'000'000'000LL);
    live.OnApMap(m);
    rec.OnApMap(m);
  }
  EXPECT_EQ(live.maps_kept(), 1u);
  EXPECT_EQ(rec.maps_kept(), 10u);
}

TEST(ViewState, GroundTruthGivesTheXyErrorOfKeptPoses) {
  ViewState s(ViewState::Mode::kRecording, {});
  Trajectory gt;
  for (int i = 0; i <= 10; ++i) {
    StampedPose p;
    p.t_ns = i * 1'000'000'000LL;
    p.pose.translation() = Eigen::Vector3d(i, 0, 0);
    gt.push_back(p);
  }
  s.SetGroundTruth(gt);
  for (int i = 0; i <= 10; ++i) s.OnPose(PoseAt(i * 1'000'000'000LL, i, 0.5));
  EXPECT_EQ(s.error_points(), 11u);
  EXPECT_NE(s.SnapshotJson().find(",0.500]"), std::string::npos);
}

// ---- the server -------------------------------------------------------------

std::string Exchange(int port, const std::string& request) {
  const int fd = ConnectLoopback(port);
  if (fd < 0) return "";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string r = ReadFor(fd, std::chrono::seconds(5));
  ::close(fd);
  return r;
}

std::string Get(int port, const std::string& path) {
  return Exchange(
      port, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n\r\n");
}

class ViewServer : public ::testing::Test {
 protected:
  void StartServer(HttpLimits limits) {
    server_ = std::make_unique<HttpServer>(limits);
    server_->AddFile("/", "text/html", "<p>hello</p>");
    server_->SetStream("/events", [] { return std::string("event: snapshot\ndata: {}\n\n"); });
    std::string error;
    ASSERT_TRUE(server_->Listen("127.0.0.1:0", &error)) << error;
    server_->Start();
    port_ = server_->port();
  }
  std::unique_ptr<HttpServer> server_;
  int port_ = 0;
};

TEST_F(ViewServer, ServesKnownPathsAndRefusesEverythingElse) {
  StartServer({});
  const std::string host = "Host: 127.0.0.1:" + std::to_string(port_) + "\r\n";
  EXPECT_EQ(Get(port_, "/").rfind("HTTP/1.1 200 OK", 0), 0u);
  EXPECT_NE(Get(port_, "/").find("<p>hello</p>"), std::string::npos);
  EXPECT_EQ(Get(port_, "/?x=1").rfind("HTTP/1.1 200", 0), 0u);
  EXPECT_EQ(Get(port_, "/etc/passwd").rfind("HTTP/1.1 404", 0), 0u);
  EXPECT_EQ(Get(port_, "/../index.html").rfind("HTTP/1.1 404", 0), 0u);
  EXPECT_EQ(Exchange(port_, "POST / HTTP/1.1\r\n" + host + "\r\n").rfind("HTTP/1.1 405", 0), 0u);
  EXPECT_EQ(Exchange(port_, "garbage\r\n\r\n").rfind("HTTP/1.1 400", 0), 0u);
  EXPECT_EQ(
      Exchange(port_, "GET / HTTP/1.1\r\nHost: evil.example\r\n\r\n").rfind("HTTP/1.1 403", 0), 0u);
  EXPECT_EQ(
      Exchange(port_, "GET / HTTP/1.1\r\n" + host + "X: " + std::string(100000, 'a') + "\r\n\r\n")
          .rfind("HTTP/1.1 431", 0),
      0u);
  const HttpStats st = server_->stats();
  EXPECT_EQ(st.not_found, 2u);
  EXPECT_EQ(st.bad_request, 2u);
  EXPECT_EQ(st.forbidden_host, 1u);
  EXPECT_EQ(st.too_large, 1u);
}

TEST_F(ViewServer, AnIncompleteRequestTimesOut) {
  HttpLimits limits;
  limits.request_timeout_ms = 300;
  StartServer(limits);
  const int fd = ConnectLoopback(port_);
  ::send(fd, "GET / HT", 8, MSG_NOSIGNAL);
  EXPECT_EQ(ReadFor(fd, std::chrono::seconds(5)).rfind("HTTP/1.1 408", 0), 0u);
  ::close(fd);
}

TEST_F(ViewServer, ConnectionsAndStreamsBeyondTheCapAreRefusedWhileStreamsGoOn) {
  HttpLimits limits;
  limits.max_connections = 6;
  limits.max_streams = 2;
  StartServer(limits);
  const std::string req =
      "GET /events HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port_) + "\r\n\r\n";
  const int s1 = ConnectLoopback(port_);
  ::send(s1, req.data(), req.size(), MSG_NOSIGNAL);
  EXPECT_NE(ReadFor(s1, std::chrono::seconds(5), "data: {}\n\n").find("event: snapshot"),
            std::string::npos);
  const int s2 = ConnectLoopback(port_);
  ::send(s2, req.data(), req.size(), MSG_NOSIGNAL);
  ReadFor(s2, std::chrono::seconds(5), "data: {}\n\n");
  EXPECT_EQ(Exchange(port_, req).rfind("HTTP/1.1 503", 0), 0u);  // a third stream
  // Idle sockets fill the connection table: the rest are refused.
  std::vector<int> idle;
  int refused = 0;
  for (int i = 0; i < 10; ++i) {
    const int fd = ConnectLoopback(port_);
    idle.push_back(fd);
    if (ReadFor(fd, std::chrono::milliseconds(200)).rfind("HTTP/1.1 503", 0) == 0) ++refused;
  }
  EXPECT_GE(refused, 10 - 4);
  server_->Broadcast("event: update\ndata: {\"n\":1}\n\n");
  EXPECT_NE(ReadFor(s1, std::chrono::seconds(5), "{\"n\":1}").find("{\"n\":1}"), std::string::npos);
  for (int fd : idle) ::close(fd);
  ::close(s1);
  ::close(s2);
  EXPECT_GE(server_->stats().refused_busy, 7u);
}

TEST_F(ViewServer, ASnapshotLargerThanTheBacklogLimitStillOpensTheStream) {
  HttpLimits limits;
  limits.max_stream_backlog_bytes = 64 * 1024;
  server_ = std::make_unique<HttpServer>(limits);
  // More than the kernel buffers hold for a reader with a small window.
  const std::string big = "event: snapshot\ndata: " + std::string(16 << 20, 's') + "\n\n";
  server_->SetStream("/events", [&] { return big; });
  std::string error;
  ASSERT_TRUE(server_->Listen("127.0.0.1:0", &error)) << error;
  server_->Start();
  const int port = server_->port();
  const int fd = ConnectLoopback(port);
  const std::string req =
      "GET /events HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n\r\n";
  ::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
  // Not reading for a while: the loop checks the backlog meanwhile.
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  server_->Broadcast("event: update\ndata: {}\n\n");
  const std::string got = ReadFor(fd, std::chrono::seconds(10), "event: update");
  EXPECT_NE(got.find("event: update"), std::string::npos);
  EXPECT_GT(got.size(), big.size());
  EXPECT_EQ(server_->stats().streams_dropped, 0u);
  ::close(fd);
}

TEST_F(ViewServer, AStreamThatStopsReadingIsDroppedNotBuffered) {
  HttpLimits limits;
  limits.max_stream_backlog_bytes = 1 << 20;
  StartServer(limits);
  const int fd = ConnectLoopback(port_);
  const int small = 4096;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof(small));
  const std::string req =
      "GET /events HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port_) + "\r\n\r\n";
  ::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
  const std::string chunk = "data: " + std::string(64 * 1024, 'x') + "\n\n";
  for (int i = 0; i < 200 && server_->stats().streams_dropped == 0; ++i) {
    server_->Broadcast(chunk);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (int i = 0; i < 100 && server_->open_streams() > 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(server_->stats().streams_dropped, 1u);
  EXPECT_EQ(server_->open_streams(), 0);
  ::close(fd);
}

}  // namespace
}  // namespace viwid::tool
