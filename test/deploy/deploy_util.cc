#include "deploy_util.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace viwid::deploy_test {

std::string BuildPaths::Viwidd() { return VIWIDD_PATH; }
std::string BuildPaths::ViwidTool() { return VIWID_TOOL_PATH; }
std::string BuildPaths::SourceDir() { return VIWID_SOURCE_DIR; }
std::string BuildPaths::BinaryDir() { return VIWID_BINARY_DIR; }
std::string BuildPaths::SystemdAnalyze() { return VIWID_SYSTEMD_ANALYZE; }
std::string BuildPaths::Strace() { return VIWID_STRACE; }

namespace {

// The environment as "KEY=value" strings: the current one with `env` merged
// in. Built before fork, because after fork in a process that may have other
// threads (ZeroMQ's) only async-signal-safe calls are allowed.
std::vector<std::string> MergedEnvironment(const std::map<std::string, std::string>& env) {
  std::map<std::string, std::string> merged;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string kv(*e);
    const size_t eq = kv.find('=');
    if (eq != std::string::npos) merged[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  for (const auto& [k, v] : env) {
    if (!k.empty() && k[0] == '-') {
      merged.erase(k.substr(1));
    } else {
      merged[k] = v;
    }
  }
  std::vector<std::string> out;
  for (const auto& [k, v] : merged) out.push_back(k + "=" + v);
  return out;
}

std::vector<char*> Pointers(std::vector<std::string>& strings) {
  std::vector<char*> p;
  for (auto& s : strings) p.push_back(s.data());
  p.push_back(nullptr);
  return p;
}

// Decimal digits of `v` into `buf` (async-signal-safe).
void FormatPid(pid_t v, char* buf) {
  char tmp[16];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v > 0 && n < 15);
  for (int i = 0; i < n; ++i) buf[i] = tmp[n - 1 - i];
  buf[n] = '\0';
}

// The file name of argv[0] resolved through PATH, as execvpe would; done in
// the parent for the same reason as the environment.
std::string Resolve(const std::string& program) {
  if (program.find('/') != std::string::npos) return program;
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + program;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return program;
}

}  // namespace

CommandResult RunCommand(const std::vector<std::string>& argv, std::chrono::milliseconds timeout,
                         const std::map<std::string, std::string>& env) {
  CommandResult result;
  std::vector<std::string> args = argv;
  std::vector<std::string> envs = MergedEnvironment(env);
  const std::string file = Resolve(argv.at(0));
  std::vector<char*> argp = Pointers(args), envp = Pointers(envs);
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    result.output = std::string("pipe: ") + std::strerror(errno);
    return result;
  }
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    execve(file.c_str(), argp.data(), envp.data());
    _exit(127);
  }
  close(fds[1]);
  if (pid < 0) {
    close(fds[0]);
    result.output = std::string("fork: ") + std::strerror(errno);
    return result;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  char buf[65536];
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      result.timed_out = true;
      kill(pid, SIGKILL);
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int r = poll(&p, 1, static_cast<int>(std::min<int64_t>(left.count(), 1000)));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    const ssize_t n = read(fds[0], buf, sizeof(buf));
    if (n > 0) {
      result.output.append(buf, static_cast<size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;  // every writer closed: the command (and its children) are done
    }
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!result.timed_out && WIFEXITED(status)) result.exit_status = WEXITSTATUS(status);
  return result;
}

Child::Child(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env,
             const std::string& log_path, bool set_watchdog_pid) {
  std::vector<std::string> args = argv;
  std::vector<std::string> envs = MergedEnvironment(env);
  // A slot for WATCHDOG_PID, filled in by the child with its own pid.
  std::string watchdog = "WATCHDOG_PID=" + std::string(16, '\0');
  if (set_watchdog_pid) {
    envs.erase(
        std::remove_if(envs.begin(), envs.end(),
                       [](const std::string& kv) { return kv.rfind("WATCHDOG_PID=", 0) == 0; }),
        envs.end());
    envs.push_back(watchdog);
  }
  const std::string file = Resolve(argv.at(0));
  std::vector<char*> argp = Pointers(args), envp = Pointers(envs);
  const int log = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) return;
  pid_ = fork();
  if (pid_ == 0) {
    if (set_watchdog_pid) {
      char* slot = envp[envs.size() - 1] + std::strlen("WATCHDOG_PID=");
      FormatPid(getpid(), slot);
    }
    dup2(log, STDOUT_FILENO);
    dup2(log, STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    execve(file.c_str(), argp.data(), envp.data());
    _exit(127);
  }
  close(log);
}

Child::~Child() {
  if (pid_ > 0 && !reaped_) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
}

void Child::Signal(int sig) const {
  if (pid_ > 0 && !reaped_) kill(pid_, sig);
}

std::optional<int> Child::Wait(std::chrono::milliseconds timeout, int* signal) {
  if (pid_ <= 0 || reaped_) return std::nullopt;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      reaped_ = true;
      if (WIFEXITED(status)) return WEXITSTATUS(status);
      if (signal != nullptr && WIFSIGNALED(status)) *signal = WTERMSIG(status);
      return std::nullopt;
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

bool CopyExecutable(const std::string& from, const std::string& to) {
  std::error_code ec;
  std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) return false;
  std::filesystem::permissions(to, std::filesystem::perms(0755), ec);
  return !ec;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool WriteFile(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << content;
  return static_cast<bool>(out);
}

bool IsSocket(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode);
}

bool Exists(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0;
}

std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) lines.push_back(line);
  return lines;
}

std::string SourceUnit() { return ReadFile(BuildPaths::SourceDir() + "/deploy/viwidd.service"); }

std::vector<std::string> ExecStartArgv(const std::string& unit_text) {
  std::vector<std::string> argv;
  for (const auto& [key, value] : UnitSettings(unit_text)) {
    if (key != "ExecStart") continue;
    std::stringstream words(value);
    std::string w;
    while (words >> w) argv.push_back(w);
  }
  for (std::string& a : argv) {
    if (a == "/usr/bin/viwidd") a = BuildPaths::Viwidd();
    if (a == "/etc/viwid/viwidd.textproto")
      a = BuildPaths::SourceDir() + "/deploy/viwidd.textproto";
  }
  return argv;
}

std::vector<std::pair<std::string, std::string>> UnitSettings(const std::string& unit_text) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& line : SplitLines(unit_text)) {
    if (line.empty() || line[0] == '#' || line[0] == ';' || line[0] == '[') continue;
    const size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    out.emplace_back(line.substr(0, eq), line.substr(eq + 1));
  }
  return out;
}

}  // namespace viwid::deploy_test
