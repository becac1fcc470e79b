// The viwidd process: start with defaults, status over control, --help and
// --version, clean stop on SIGTERM/SIGINT, refusal to bind insecurely, a clear
// non-zero exit when an endpoint cannot be bound or the config is broken.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include "daemon_harness.h"

namespace viwid::daemon::testing {
namespace {

// A free loopback TCP port, found by letting ZeroMQ pick one.
std::string BindEphemeral(zmq::socket_t* s) {
  s->bind("tcp://127.0.0.1:*");
  return s->get(zmq::sockopt::last_endpoint);
}

TEST(DaemonLifecycle, StartsWithDefaultsAnswersStatusAndStopsOnSigterm) {
  DaemonProcess d;
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  auto s = d.Status();
  ASSERT_TRUE(s.has_value());
  EXPECT_FALSE(s->version().empty());
  EXPECT_GE(s->uptime_s(), 0.0);
  EXPECT_EQ(s->state_dir(), d.state_dir());
  EXPECT_TRUE(s->queue_depth().count("ingest"));
  EXPECT_GT(s->peak_rss_bytes(), 0);
  double seconds = 0;
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2), &seconds), 0) << d.Log();
  EXPECT_NE(d.Log().find("stopped in"), std::string::npos) << d.Log();
}

TEST(DaemonLifecycle, SigintStopsToo) {
  DaemonProcess d;
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  kill(d.pid(), SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(d.pid(), &status, 0), d.pid());
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  // The harness must not wait for it again.
  d.Kill9();
}

TEST(DaemonLifecycle, AcceptsCountsAndRejectsEnvelopes) {
  DaemonProcess d;
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  Producer p(d.context(), d.input_endpoint());
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(p.Send(OdometryAt(1'000'000'000 + i * 10'000'000, 0.01 * i, 0, 0)));
  }
  v1::Envelope bad = OdometryAt(2'000'000'000, 0, 0, 0);
  bad.mutable_odometry()->mutable_pose()->mutable_orientation()->set_w(0.5);  // |q| != 1
  ASSERT_TRUE(p.Send(bad));
  auto s = WaitForStatus(
      &d,
      [](const v1::Status& st) {
        return MapValue(st.received(), "odometry") == 10 &&
               MapValue(st.rejected(), "odometry/non_unit_quaternion") == 1;
      },
      std::chrono::seconds(5));
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(MapValue(s->received(), "odometry"), 10u) << s->DebugString();
  EXPECT_EQ(MapValue(s->rejected(), "odometry/non_unit_quaternion"), 1u) << s->DebugString();
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
}

TEST(DaemonLifecycle, HelpAndVersion) {
  std::string out;
  EXPECT_EQ(DaemonProcess::RunToCompletion({"--help"}, &out), 0) << out;
  EXPECT_NE(out.find("--config"), std::string::npos) << out;
  EXPECT_NE(out.find("--state_dir"), std::string::npos) << out;
  EXPECT_EQ(DaemonProcess::RunToCompletion({"--version"}, &out), 0) << out;
  EXPECT_NE(out.find('.'), std::string::npos) << out;
}

TEST(DaemonLifecycle, PrintConfigShowsDefaultsAndResolvedEndpoints) {
  std::string out;
  ASSERT_EQ(DaemonProcess::RunToCompletion({"--print_config", "--runtime_dir=/tmp/x"}, &out), 0)
      << out;
  EXPECT_NE(out.find("reorder_lateness_s"), std::string::npos) << out;
  EXPECT_NE(out.find("ipc:///tmp/x/input.sock"), std::string::npos) << out;
}

TEST(DaemonLifecycle, BindFailureExitsNonZeroNamingTheEndpoint) {
  zmq::context_t ctx;
  zmq::socket_t holder(ctx, zmq::socket_type::pull);
  const std::string taken = BindEphemeral(&holder);
  DaemonProcess d;
  std::string out;
  const int rc = DaemonProcess::RunToCompletion(
      {"--runtime_dir=" + d.runtime_dir(), "--state_dir=" + d.state_dir(), "--input=" + taken},
      &out);
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find(taken), std::string::npos) << out;
  EXPECT_NE(out.find("Address already in use"), std::string::npos) << out;
}

TEST(DaemonLifecycle, RefusesRemoteTcpWithoutCurve) {
  DaemonProcess d;
  std::string out;
  const int rc = DaemonProcess::RunToCompletion(
      {"--runtime_dir=" + d.runtime_dir(), "--state_dir=" + d.state_dir(),
       "--publish=tcp://0.0.0.0:45999"},
      &out);
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find("CurveZMQ"), std::string::npos) << out;
}

TEST(DaemonLifecycle, BrokenConfigExitsNonZeroWithLine) {
  DaemonProcess d;
  d.SetConfig("limits {\n  no_such_field: 3\n}\n");
  std::string error;
  EXPECT_FALSE(d.Start(&error));
  EXPECT_NE(error.find("no_such_field"), std::string::npos) << error;
}

TEST(DaemonLifecycle, InsecureRemoteAllowedWithLoudWarning) {
  DaemonProcess d;
  d.SetConfig("endpoints { allow_insecure_remote: true }\n");
  std::string error;
  ASSERT_TRUE(d.Start(&error, {"--publish=tcp://0.0.0.0:*"})) << error;
  EXPECT_NE(d.Log().find("INSECURE"), std::string::npos) << d.Log();
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
}

}  // namespace
}  // namespace viwid::daemon::testing
