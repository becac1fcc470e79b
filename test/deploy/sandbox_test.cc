// viwidd inside the unit's sandbox, checked without systemd: the daemon runs
// as ExecStart= runs it, under strace, through a realistic session (start,
// a simulated run with raw CSI replayed as fast as it takes it, status, a map
// save, SIGTERM), and every system call, socket family, memory mapping and
// path it touched is held against what deploy/viwidd.service allows:
// SystemCallFilter=, RestrictAddressFamilies=, MemoryDenyWriteExecute=,
// ProtectSystem=strict (writes only in the state and runtime directories),
// ProtectHome=, ProcSubset=pid and PrivateDevices=. A hardening line that
// would kill or break the daemon on a real system fails here first. A second
// session runs the CurveZMQ path (keys, TCP on loopback, the ZAP handler, an
// allowed and a denied client) against the same rules. The nexmon_csi
// bridge (`viwid nexmon`) is traced the same way against
// deploy/viwid-nexmon.service.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <functional>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "deploy_util.h"
#include "notify_socket.h"
#include "strace_log.h"

namespace viwid::deploy_test {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

bool HasPrefix(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

bool Under(const std::string& path, const std::string& dir) {
  return path == dir || HasPrefix(path, dir + "/");
}

std::vector<std::string> UnitValues(const std::string& key,
                                    const std::string& unit_text = SourceUnit()) {
  std::vector<std::string> values;
  for (const auto& [k, v] : UnitSettings(unit_text)) {
    if (k == key) values.push_back(v);
  }
  return values;
}

// /proc entries ProcSubset=pid keeps: the process directories.
bool ProcessEntry(const std::string& path) {
  static const std::regex pid_dir(R"(^/proc/(self|thread-self|[0-9]+)(/.*)?$)");
  return std::regex_match(path, pid_dir);
}

// Reads the sandbox hides but whose failure the reader handles: glibc's malloc
// reads overcommit_memory once to decide whether it may shrink arenas in
// place, and without it takes the behaviour of the default setting.
bool HarmlessProbe(const PathAccess& a) {
  return !a.write && a.path == "/proc/sys/vm/overcommit_memory";
}

// What PrivateDevices= leaves in its /dev.
bool PrivateDevice(const std::string& path) {
  static const std::set<std::string> nodes = {
      "/dev/null", "/dev/zero", "/dev/full",  "/dev/random", "/dev/urandom", "/dev/tty",
      "/dev/ptmx", "/dev",      "/dev/stdin", "/dev/stdout", "/dev/stderr",  "/dev/fd"};
  return nodes.count(path) > 0 || HasPrefix(path, "/dev/pts/") || HasPrefix(path, "/dev/shm/") ||
         HasPrefix(path, "/dev/mqueue/") || HasPrefix(path, "/dev/fd/");
}

class Sandbox : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(BuildPaths::Strace().empty())
        << "strace is needed (deploy/install-deps.sh installs it)";
    ASSERT_FALSE(BuildPaths::SystemdAnalyze().empty())
        << "systemd-analyze is needed (package systemd; deploy/install-deps.sh)";
    // Some containers forbid ptrace; then there is nothing to trace with.
    const CommandResult probe =
        RunCommand({BuildPaths::Strace(), "-f", "-o", "/dev/null", "/bin/true"});
    if (probe.exit_status != 0) GTEST_SKIP() << "strace cannot trace here: " << probe.output;
    run_ = dir_.path() + "/run";
    state_ = dir_.path() + "/state";
    ASSERT_EQ(mkdir(run_.c_str(), 0750), 0);
    ASSERT_EQ(mkdir(state_.c_str(), 0700), 0);
  }

  // Runs viwidd as ExecStart= does (with `config` instead of the shipped
  // configuration when given) under strace, runs `session` once it is ready,
  // stops it with SIGTERM; returns the parsed trace.
  StraceLog TraceDaemon(const std::string& config, const std::function<void()>& session) {
    NotifySocket ns(dir_.path() + "/notify");
    EXPECT_TRUE(ns.ok());
    std::vector<std::string> argv = {BuildPaths::Strace(), "-f", "-qq", "-y", "-s", "512", "-o",
                                     trace_path(),         "--"};
    // viwidd and the shipped configuration run from copies in the sandbox's
    // directory, never from the clone: the rules are about the paths of the
    // installed daemon (/usr/bin/viwidd, /etc/viwid), and a clone under a
    // home directory is hidden by ProtectHome= itself.
    const std::string exe = dir_.path() + "/viwidd";
    const std::string shipped_copy = dir_.path() + "/viwidd.textproto";
    EXPECT_TRUE(CopyExecutable(viwidd_, exe));
    EXPECT_TRUE(WriteFile(shipped_copy,
                          ReadFile(BuildPaths::SourceDir() + "/deploy/viwidd.textproto")));
    for (const std::string& a : ExecStartArgv(SourceUnit())) {
      if (a == BuildPaths::Viwidd()) {
        argv.push_back(exe);
      } else if (a == BuildPaths::SourceDir() + "/deploy/viwidd.textproto") {
        argv.push_back(config.empty() ? shipped_copy : config);
      } else {
        argv.push_back(a);
      }
    }
    // The environment systemd gives the service (HOME of the postinst's user).
    Child tracer(argv,
                 {{"NOTIFY_SOCKET", ns.path()},
                  {"WATCHDOG_USEC", "1000000"},
                  {"-WATCHDOG_PID", ""},
                  {"RUNTIME_DIRECTORY", run_},
                  {"STATE_DIRECTORY", state_},
                  {"HOME", "/nonexistent"}},
                 dir_.path() + "/viwidd.log");
    EXPECT_TRUE(tracer.started());
    const bool ready =
        ns.ReadUntil([](const Notification& n) { return n.Has("READY=1"); }, seconds(60));
    EXPECT_TRUE(ready) << ReadFile(dir_.path() + "/viwidd.log");
    if (ready) session();
    // SIGTERM to viwidd itself (the trace's first pid), as systemd stops it.
    StraceLog early = ParseStrace(ReadFile(trace_path()));
    EXPECT_GT(early.first_pid, 0);
    if (early.first_pid > 0) kill(early.first_pid, SIGTERM);
    EXPECT_EQ(tracer.Wait(seconds(60)), std::optional<int>(0))
        << ReadFile(dir_.path() + "/viwidd.log");
    return ParseStrace(ReadFile(trace_path()));
  }

  // The realistic session: raw CSI replayed at full speed, status, map save.
  StraceLog TraceSession() {
    const std::string rec = dir_.path() + "/office.viwidrec";
    const CommandResult sim = RunCommand({BuildPaths::ViwidTool(), "simulate", "--output", rec,
                                          "--duration", "30", "--csi", "--seed", "3"},
                                         seconds(120));
    EXPECT_EQ(sim.exit_status, 0) << sim.output;
    StraceLog log = TraceDaemon("", [&] {
      const CommandResult replay = RunCommand(
          {BuildPaths::ViwidTool(), "replay", rec, "--fast", "--runtime-dir", run_}, seconds(120));
      EXPECT_EQ(replay.exit_status, 0) << replay.output;
      const CommandResult status =
          RunCommand({BuildPaths::ViwidTool(), "status", "--runtime-dir", run_});
      EXPECT_EQ(status.exit_status, 0) << status.output;
      EXPECT_NE(status.output.find("received: csi"), std::string::npos) << status.output;
      const CommandResult save =
          RunCommand({BuildPaths::ViwidTool(), "map", "save", "--runtime-dir", run_});
      EXPECT_EQ(save.exit_status, 0) << save.output;
    });
    EXPECT_TRUE(Exists(state_ + "/ap_map.bin"));
    return log;
  }

  // The CurveZMQ session: control on TCP behind CURVE, one allowed client
  // and one with an unknown key (keys from the real `viwid keygen`).
  StraceLog TraceCurveSession() {
    const std::string keys = dir_.path() + "/keys";
    auto keygen = [](const std::string& out, const std::string& name) {
      const CommandResult r =
          RunCommand({BuildPaths::ViwidTool(), "keygen", "--output", out, "--name", name});
      EXPECT_EQ(r.exit_status, 0) << r.output;
      return out + "/" + name;
    };
    const std::string server = keygen(keys, "server");
    const std::string base = keygen(dir_.path() + "/base", "base");
    const std::string intruder = keygen(dir_.path() + "/intruder", "intruder");
    EXPECT_EQ(mkdir((keys + "/clients").c_str(), 0755), 0);
    EXPECT_TRUE(WriteFile(keys + "/clients/base.key", ReadFile(base + ".key")));
    // On loopback (IPAddressAllow=localhost); a port per process, so that
    // parallel runs of this test do not meet, and below the kernel's
    // ephemeral range (32768-60999): the other tests' kernel-chosen ports
    // and connections live there, and one of them once held this port
    // ("Address already in use" in a CI run when it was 40000-59999).
    const std::string control = "tcp://127.0.0.1:" + std::to_string(20000 + getpid() % 12000);
    const std::string config = dir_.path() + "/curve.textproto";
    EXPECT_TRUE(WriteFile(
        config, "endpoints { control: \"" + control + "\" curve_secret_key_file: \"" + server +
                    ".secret\" curve_allowed_clients_dir: \"" + keys + "/clients\" }\n"));
    return TraceDaemon(config, [&] {
      const CommandResult in =
          RunCommand({BuildPaths::ViwidTool(), "status", "--endpoint", control, "--server-key",
                      server + ".key", "--client-key", base, "--timeout-ms", "10000"});
      EXPECT_EQ(in.exit_status, 0) << in.output;
      EXPECT_NE(in.output.find("auth/allowed"), std::string::npos) << in.output;
      const CommandResult out =
          RunCommand({BuildPaths::ViwidTool(), "status", "--endpoint", control, "--server-key",
                      server + ".key", "--client-key", intruder, "--timeout-ms", "300"});
      EXPECT_EQ(out.exit_status, 1) << out.output;
    });
  }

  std::string trace_path() const { return dir_.path() + "/trace"; }

  // Below /tmp, not $TMPDIR: the directory stands in for the unit's state and
  // runtime directories, and a $TMPDIR under a home directory is hidden.
  TempDir dir_{"sandbox", "/tmp"};
  std::string run_, state_;
  std::string viwidd_ = BuildPaths::Viwidd();  // the daemon as built (copied to run)
};

// Every system call, socket family, mapping and path in `log` is one the
// unit allows; returns the number of writes below the state directory.
size_t ExpectAllowedByTheUnit(const StraceLog& log, const std::string& run,
                              const std::string& state, const std::string& unit = SourceUnit()) {
  EXPECT_FALSE(log.syscalls.empty());

  // SystemCallFilter=: every call made is in the allowed set.
  const CommandResult groups_out =
      RunCommand({BuildPaths::SystemdAnalyze(), "syscall-filter", "--no-pager"});
  EXPECT_EQ(groups_out.exit_status, 0) << groups_out.output;
  const auto groups = ParseSyscallGroups(groups_out.output);
  EXPECT_GT(groups.count("@system-service"), 0u);
  const std::vector<std::string> filter = UnitValues("SystemCallFilter", unit);
  EXPECT_FALSE(filter.empty());
  const std::set<std::string> allowed = AllowedSyscalls(filter, groups);
  for (const std::string& s : log.syscalls) {
    EXPECT_EQ(allowed.count(s), 1u) << "viwidd calls " << s << ", which SystemCallFilter= denies";
  }

  // RestrictAddressFamilies=.
  std::set<std::string> families;
  for (const std::string& v : UnitValues("RestrictAddressFamilies", unit)) {
    std::stringstream words(v);
    std::string w;
    while (words >> w) families.insert(w);
  }
  for (const std::string& f : log.socket_families) {
    EXPECT_EQ(families.count(f), 1u) << "viwidd opens an " << f << " socket";
  }
  EXPECT_EQ(log.socket_families.count("AF_UNIX"), 1u) << "the ipc sockets were never opened?";

  // MemoryDenyWriteExecute=.
  for (const std::string& call : log.executable_memory) ADD_FAILURE() << "W+X memory: " << call;

  // ProtectSystem=strict: writes only below StateDirectory= and
  // RuntimeDirectory= (and /proc of its own threads: thread names); relative
  // paths would resolve against WorkingDirectory=/, which is read-only.
  // ProtectHome=, ProcSubset=pid, PrivateDevices=: nothing read there.
  size_t writes_in_state = 0;
  for (const PathAccess& a : log.paths) {
    const std::string what = a.syscall + " " + a.path;
    if (a.write) {
      const bool ok = Under(a.path, run) || Under(a.path, state) || ProcessEntry(a.path) ||
                      a.path == "/dev/null";
      EXPECT_TRUE(ok) << "write outside the state/runtime directories: " << what;
      writes_in_state += Under(a.path, state);
    }
    EXPECT_EQ(a.path[0], '/') << "relative path: " << what;
    for (const char* hidden : {"/home", "/root", "/run/user"}) {
      EXPECT_FALSE(Under(a.path, hidden)) << "ProtectHome= hides " << what;
    }
    if (Under(a.path, "/proc") && !HarmlessProbe(a)) {
      EXPECT_TRUE(ProcessEntry(a.path)) << "ProcSubset=pid hides " << what;
    }
    if (Under(a.path, "/dev")) {
      EXPECT_TRUE(PrivateDevice(a.path)) << "PrivateDevices= hides " << what;
    }
  }
  return writes_in_state;
}

TEST_F(Sandbox, EverythingTheDaemonDoesIsAllowedByTheUnit) {
  const StraceLog log = TraceSession();
  EXPECT_GT(ExpectAllowedByTheUnit(log, run_, state_), 0u) << "the checkpoint was never written?";
}

TEST_F(Sandbox, TheCurveZmqPathIsAllowedByTheUnit) {
  const StraceLog log = TraceCurveSession();
  EXPECT_TRUE(log.socket_families.count("AF_INET") + log.socket_families.count("AF_INET6") > 0)
      << "no TCP socket in the CurveZMQ session?";
  ExpectAllowedByTheUnit(log, run_, state_);
}

// The nexmon_csi bridge as deploy/viwid-nexmon.service runs it (ExecStart=
// with $NEXMON_ARGS, the listen address on loopback), under strace, through
// frames arriving over UDP (a valid one, junk) and SIGTERM: every call,
// socket family and path is one that unit allows.
TEST_F(Sandbox, TheNexmonBridgeStaysInsideItsUnit) {
  const std::string unit = ReadFile(BuildPaths::SourceDir() + "/deploy/viwid-nexmon.service");
  const std::string exe = dir_.path() + "/viwid";
  ASSERT_TRUE(CopyExecutable(BuildPaths::ViwidTool(), exe));
  std::vector<std::string> argv = {BuildPaths::Strace(), "-f", "-qq", "-y", "-s", "512", "-o",
                                   trace_path(), "--"};
  for (const std::string& a : ExecStartArgv(unit)) {
    if (a == "/usr/bin/viwid") {
      argv.push_back(exe);
    } else if (a == "/run/viwid") {
      argv.push_back(run_);
    } else if (a == "$NEXMON_ARGS") {
      for (const char* x : {"--listen", "127.0.0.1:0", "--cores", "0x1"}) argv.push_back(x);
    } else {
      argv.push_back(a);
    }
  }
  const std::string log = dir_.path() + "/bridge.log";
  Child tracer(argv, {{"HOME", "/nonexistent"}}, log);
  ASSERT_TRUE(tracer.started());
  std::smatch m;
  static const std::regex listening(R"(listening on 127\.0\.0\.1:([0-9]+))");
  std::string out;
  for (int i = 0; i < 1000 && !std::regex_search(out = ReadFile(log), m, listening); ++i) {
    usleep(10000);
  }
  ASSERT_TRUE(std::regex_search(out, m, listening)) << out;
  // One 20 MHz int16 frame of core 0 on channel 36 (chanspec 0xd024; a complete
  // packet with --cores 0x1), and junk.
  std::string frame = {'\x11', '\x11', static_cast<char>(-50), '\x08', 2, 0, 0, 0, 0, 1,
                       '\x10', 0, 0, 0, 36, '\xd0', 101, 0};
  for (int i = 0; i < 64; ++i) frame += std::string{static_cast<char>(i), 0, 1, 0};
  for (const std::string& datagram : {frame, std::string("junk"), frame.substr(0, 40)}) {
    const CommandResult sent = RunCommand(
        {"/usr/bin/python3", "-c",
         "import socket,sys; socket.socket(socket.AF_INET, socket.SOCK_DGRAM).sendto("
         "bytes.fromhex(sys.argv[1]), ('127.0.0.1', int(sys.argv[2])))",
         [&] {
           std::string hex;
           for (unsigned char c : datagram) {
             static const char* digits = "0123456789abcdef";
             hex += digits[c >> 4];
             hex += digits[c & 15];
           }
           return hex;
         }(),
         m[1].str()});
    ASSERT_EQ(sent.exit_status, 0) << sent.output;
  }
  for (int i = 0; i < 300 && ReadFile(log).find("frames 3") == std::string::npos; ++i) {
    usleep(10000);
  }
  StraceLog early = ParseStrace(ReadFile(trace_path()));
  ASSERT_GT(early.first_pid, 0);
  kill(early.first_pid, SIGTERM);
  EXPECT_EQ(tracer.Wait(seconds(30)), std::optional<int>(0)) << ReadFile(log);
  EXPECT_NE(ReadFile(log).find("stopped: frames 3, packets 1, malformed 2"), std::string::npos)
      << ReadFile(log);
  const StraceLog trace = ParseStrace(ReadFile(trace_path()));
  EXPECT_EQ(trace.socket_families.count("AF_INET"), 1u) << "the UDP socket was never opened?";
  EXPECT_EQ(ExpectAllowedByTheUnit(trace, run_, state_, unit), 0u) << "the bridge wrote files";
}

// A clone under a home directory, where most people clone: its viwidd is
// below $HOME, which ProtectHome= hides. The daemon as built here is copied
// there, started from there as the session above starts it, asked for its
// status and stopped; the trace must pass the same rules. (Run directly from
// the clone, the trace's execve is below $HOME and fails them.)
TEST_F(Sandbox, ADaemonBuiltUnderAHomeDirectoryPassesToo) {
  const char* home_env = std::getenv("HOME");
  const std::string home = home_env ? home_env : "";
  if (!Under(home, "/home") && !Under(home, "/root")) {
    GTEST_SKIP() << "$HOME (" << home << ") is not below /home or /root";
  }
  std::optional<TempDir> clone;
  try {
    clone.emplace("clone", home);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "cannot write below $HOME (" << home << "): " << e.what();
  }
  viwidd_ = clone->path() + "/viwidd";
  ASSERT_TRUE(CopyExecutable(BuildPaths::Viwidd(), viwidd_));
  const StraceLog log = TraceDaemon("", [&] {
    const CommandResult status =
        RunCommand({BuildPaths::ViwidTool(), "status", "--runtime-dir", run_});
    EXPECT_EQ(status.exit_status, 0) << status.output;
  });
  ASSERT_FALSE(log.paths.empty());
  ExpectAllowedByTheUnit(log, run_, state_);
}

TEST(SandboxChecks, CatchWhatTheUnitWouldRefuse) {
  // The checks above can fail: a made-up trace with one of each violation.
  const std::string trace =
      "100 execve(\"/usr/bin/viwidd\", [\"viwidd\"], 0x7ffd /* 3 vars */) = 0\n"
      "100 socket(AF_NETLINK, SOCK_RAW|SOCK_CLOEXEC, NETLINK_ROUTE) = 3<NETLINK:[1]>\n"
      "100 mprotect(0x7f0000000000, 4096, PROT_READ|PROT_EXEC) = 0\n"
      "101 openat(3</var/lib/viwid>, \"ap_map.bin\", O_WRONLY|O_CREAT|O_TRUNC, 0600) = 4\n"
      "101 openat(AT_FDCWD, \"/proc/meminfo\", O_RDONLY) = 5</proc/meminfo>\n"
      "101 bind(6<TCPv6:[7]>, {sa_family=AF_INET6, sin6_port=htons(7703), "
      "sin6_flowinfo=htonl(0), inet_pton(AF_INET6, \"::ffff:127.0.0.1\", &sin6_addr), "
      "sin6_scope_id=0}, 28) = 0\n"
      "101 mount(\"x\", \"/y\", NULL, 0, NULL) = -1 EPERM (Operation not permitted)\n";
  const StraceLog log = ParseStrace(trace);
  EXPECT_EQ(log.first_pid, 100);
  EXPECT_EQ(log.socket_families, std::set<std::string>{"AF_NETLINK"});
  EXPECT_EQ(log.executable_memory.size(), 1u);
  ASSERT_EQ(log.paths.size(), 3u);
  EXPECT_EQ(log.paths[1].path, "/var/lib/viwid/ap_map.bin");
  EXPECT_TRUE(log.paths[1].write);
  EXPECT_FALSE(log.paths[2].write);
  EXPECT_FALSE(ProcessEntry(log.paths[2].path));

  const std::map<std::string, std::vector<std::string>> groups = {
      {"@default", {"execve", "exit_group"}},
      {"@system-service", {"@default", "openat", "socket", "mount"}},
      {"@mount", {"mount"}}};
  const std::set<std::string> allowed = AllowedSyscalls({"@system-service", "~@mount"}, groups);
  EXPECT_EQ(allowed.count("mount"), 0u);
  EXPECT_EQ(allowed.count("openat"), 1u);
  EXPECT_EQ(allowed.count("execve"), 1u);
}

}  // namespace
}  // namespace viwid::deploy_test
