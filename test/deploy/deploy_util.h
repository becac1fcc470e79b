// Helpers of the deployment tests: run a command and capture its output,
// start a long-running child with a chosen environment, temporary
// directories, files. Test-only code; every call either succeeds or reports
// what failed in a string the test prints.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "viwid/io/temp_dir.h"

namespace viwid::deploy_test {

// Paths of the build, set by test/deploy/CMakeLists.txt.
struct BuildPaths {
  static std::string Viwidd();
  static std::string ViwidTool();
  static std::string SourceDir();
  static std::string BinaryDir();
  static std::string SystemdAnalyze();  // "" when the build found none
  static std::string Strace();          // "" when the build found none
};

struct CommandResult {
  int exit_status = -1;  // -1: did not exit normally (signal, timeout, exec failure)
  std::string output;    // stdout and stderr, interleaved
  bool timed_out = false;
};

// Runs argv[0] (looked up in PATH) with argv, env added to (and overriding)
// the current environment (a key "-NAME" removes NAME), and returns when it exits or after
// `timeout` (then it is killed).
CommandResult RunCommand(const std::vector<std::string>& argv,
                         std::chrono::milliseconds timeout = std::chrono::seconds(60),
                         const std::map<std::string, std::string>& env = {});

// A child process that runs until stopped. Its stdout and stderr go to
// `log_path`. If `set_watchdog_pid`, WATCHDOG_PID is set to the child's own
// pid before exec, as systemd does.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env,
        const std::string& log_path, bool set_watchdog_pid = false);
  ~Child();  // SIGKILL if still running
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  bool started() const { return pid_ > 0; }
  void Signal(int sig) const;
  // The exit status once it exited within `timeout`; nullopt otherwise (or
  // when it died of a signal: then *signal holds it).
  std::optional<int> Wait(std::chrono::milliseconds timeout, int* signal = nullptr);

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
};

// A fresh directory "viwid-<tag>-XXXXXX" under $TMPDIR (or /tmp), or
// under `base` when given, removed with its contents.
class TempDir : public io::TempDir {
 public:
  explicit TempDir(const std::string& tag, const std::string& base = "")
      : io::TempDir("viwid-" + tag + "-", base) {}
};

std::string ReadFile(const std::string& path);  // "" if unreadable
bool WriteFile(const std::string& path, const std::string& content);
// Copies a file and makes the copy executable (0755).
bool CopyExecutable(const std::string& from, const std::string& to);
bool IsSocket(const std::string& path);
bool Exists(const std::string& path);
std::vector<std::string> SplitLines(const std::string& text);
// The ExecStart= command line of the unit with the installed paths
// (/usr/bin/viwidd, /etc/viwid/viwidd.textproto) replaced by the built binary
// and the source tree's configuration: viwidd run exactly as systemd would.
std::vector<std::string> ExecStartArgv(const std::string& unit_text);
// The source tree's unit, deploy/viwidd.service.
std::string SourceUnit();
// "KEY=value" lines of the unit file, in order (comments and sections skipped).
std::vector<std::pair<std::string, std::string>> UnitSettings(const std::string& unit_text);

}  // namespace viwid::deploy_test
