// viwidd run as systemd runs it (the unit's ExecStart= with the shipped
// configuration, RUNTIME_DIRECTORY, STATE_DIRECTORY, NOTIFY_SOCKET,
// WATCHDOG_USEC and WATCHDOG_PID = its own pid), with this test as the
// service manager: READY=1 comes only once the three sockets are bound and
// the control socket answers, WATCHDOG=1 keeps coming at WatchdogSec/2,
// STOPPING=1 comes at SIGTERM, and a daemon that cannot bind never says READY.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <string>

#include "deploy_util.h"
#include "notify_socket.h"
#include "viwid/client/control.h"
#include "viwid/client/endpoints.h"

namespace viwid::deploy_test {
namespace {

using std::chrono::milliseconds;

bool Ready(const Notification& n) { return n.Has("READY=1"); }

TEST(ServiceNotify, ReadyOnlyOnceBoundThenWatchdogThenStoppingAtSigterm) {
  TempDir dir("notify");
  // What RuntimeDirectory= and StateDirectory= create before ExecStart.
  const std::string run = dir.path() + "/run", state = dir.path() + "/state";
  ASSERT_EQ(mkdir(run.c_str(), 0750), 0);
  ASSERT_EQ(mkdir(state.c_str(), 0700), 0);
  NotifySocket ns(dir.path() + "/notify");
  ASSERT_TRUE(ns.ok());

  const std::vector<std::string> argv = ExecStartArgv(SourceUnit());
  ASSERT_GE(argv.size(), 3u) << "ExecStart= of deploy/viwidd.service";
  // WatchdogSec=0.6s: pings every 300 ms, so a few arrive within a second.
  Child daemon(argv,
               {{"NOTIFY_SOCKET", ns.path()},
                {"WATCHDOG_USEC", "600000"},
                {"RUNTIME_DIRECTORY", run},
                {"STATE_DIRECTORY", state}},
               dir.path() + "/viwidd.log", /*set_watchdog_pid=*/true);
  ASSERT_TRUE(daemon.started());

  // At the moment READY=1 arrives: are the sockets there, does control answer?
  bool sockets_at_ready = false, control_at_ready = false;
  std::string control_error;
  const client::Endpoints ep = client::EndpointsInRuntimeDir(run);
  const bool ready = ns.ReadUntil(Ready, milliseconds(20000), [&](const Notification& n) {
    if (!Ready(n)) return;
    sockets_at_ready = IsSocket(run + "/input.sock") && IsSocket(run + "/publish.sock") &&
                       IsSocket(run + "/control.sock");
    client::ControlOptions options;
    options.timeout_ms = 1000;
    options.attempts = 1;
    client::ControlClient control(ep.control, options);
    const auto status = control.Status();
    control_at_ready = status.ok();
    if (!status.ok()) control_error = status.error();
  });
  ASSERT_TRUE(ready) << "no READY=1 within 20 s; log:\n" << ReadFile(dir.path() + "/viwidd.log");
  EXPECT_TRUE(sockets_at_ready) << "READY=1 came before the ipc sockets existed in " << run;
  EXPECT_TRUE(control_at_ready) << "the control socket did not answer right after READY=1: "
                                << control_error;
  // ReadUntil stopped at READY=1, so everything before it came earlier.
  EXPECT_EQ(ns.Count("WATCHDOG=1"), 0u) << "WATCHDOG=1 before READY=1";
  EXPECT_NE(ns.notifications().back().text.find("STATUS="), std::string::npos);

  // The watchdog keeps coming, at about WATCHDOG_USEC / 2.
  const size_t before = ns.Count("WATCHDOG=1");
  ns.ReadUntil([&](const Notification&) { return ns.Count("WATCHDOG=1") >= before + 4; },
               milliseconds(10000));
  EXPECT_GE(ns.Count("WATCHDOG=1"), before + 4) << "WATCHDOG=1 stopped coming";
  EXPECT_EQ(ns.Count("STOPPING=1"), 0u);

  daemon.Signal(SIGTERM);
  const bool stopping =
      ns.ReadUntil([](const Notification& n) { return n.Has("STOPPING=1"); }, milliseconds(10000));
  EXPECT_TRUE(stopping) << "no STOPPING=1 after SIGTERM";
  int sig = 0;
  EXPECT_EQ(daemon.Wait(milliseconds(15000), &sig), std::optional<int>(0))
      << "viwidd did not exit 0 after SIGTERM (signal " << sig << ")";
  const std::string log = ReadFile(dir.path() + "/viwidd.log");
  EXPECT_NE(log.find("systemd watchdog: ping every 300 ms"), std::string::npos) << log;
}

TEST(ServiceNotify, NoReadyWhenTheSocketsCannotBeBound) {
  TempDir dir("notify-fail");
  // A runtime directory that cannot exist: a regular file is in the way.
  const std::string blocker = dir.path() + "/not-a-dir";
  ASSERT_TRUE(WriteFile(blocker, "x"));
  NotifySocket ns(dir.path() + "/notify");
  ASSERT_TRUE(ns.ok());
  Child daemon(ExecStartArgv(SourceUnit()),
               {{"NOTIFY_SOCKET", ns.path()},
                {"WATCHDOG_USEC", "600000"},
                {"RUNTIME_DIRECTORY", blocker + "/run"},
                {"STATE_DIRECTORY", dir.path() + "/state"}},
               dir.path() + "/viwidd.log", /*set_watchdog_pid=*/true);
  ASSERT_TRUE(daemon.started());
  EXPECT_EQ(daemon.Wait(milliseconds(15000)), std::optional<int>(1))
      << ReadFile(dir.path() + "/viwidd.log");
  // Whatever it sent before exiting is queued in the socket by now.
  ns.ReadUntil([](const Notification&) { return false; }, milliseconds(200));
  EXPECT_EQ(ns.Count("READY=1"), 0u) << "READY=1 from a daemon that could not bind";
  EXPECT_EQ(ns.Count("WATCHDOG=1"), 0u);
}

}  // namespace
}  // namespace viwid::deploy_test
