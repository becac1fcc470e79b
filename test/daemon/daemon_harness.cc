#include "daemon_harness.h"

#include <fcntl.h>
#include <grp.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#ifndef VIWIDD_PATH
#error "VIWIDD_PATH must name the built viwidd"
#endif

namespace viwid::daemon::testing {

namespace {

void RemoveTree(const std::string& path) {
  // Only ever our own mkdtemp directory.
  const std::string cmd = "rm -rf '" + path + "'";
  if (std::system(cmd.c_str()) != 0) {
    // Best effort: a leftover temp directory is not a test failure.
  }
}

struct SpawnOptions {
  std::vector<std::string> env;                   // "NAME=value" added
  std::optional<std::pair<uid_t, gid_t>> run_as;  // drop to this user before exec
  int output_fd = -1;                             // stdout/stderr here instead of the log file
};

// The built viwidd, or for A/B benchmarks of two builds side by side the one
// named by VIWID_BENCH_VIWIDD (daemon_bench; tests never set it).
const char* ViwiddPath() {
  const char* other = std::getenv("VIWID_BENCH_VIWIDD");
  return other != nullptr && *other != '\0' ? other : VIWIDD_PATH;
}

pid_t Spawn(const std::vector<std::string>& args, const std::string& log_path,
            const SpawnOptions& options = {}) {
  const char* viwidd = ViwiddPath();
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(viwidd));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = options.output_fd >= 0
                       ? options.output_fd
                       : open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    // The test runner may block signals; the daemon must see a clean mask.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    for (const auto& kv : options.env) putenv(const_cast<char*>(kv.c_str()));
    if (options.run_as) {
      if (setgroups(0, nullptr) != 0 || setgid(options.run_as->second) != 0 ||
          setuid(options.run_as->first) != 0) {
        _exit(126);
      }
    }
    execv(viwidd, argv.data());
    _exit(127);
  }
  return pid;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

DaemonProcess::DaemonProcess() {
  char tmpl[] = "/tmp/viwidd-test-XXXXXX";
  if (mkdtemp(tmpl) != nullptr) dir_ = tmpl;
}

DaemonProcess::~DaemonProcess() {
  if (pid_ > 0) Kill9();
  if (!dir_.empty()) RemoveTree(dir_);
}

bool DaemonProcess::Start(std::string* error, const std::vector<std::string>& extra_args,
                          const std::vector<std::string>& env) {
  std::vector<std::string> args = {"--runtime_dir=" + runtime_dir(), "--state_dir=" + state_dir()};
  if (!config_text_.empty()) {
    const std::string path = dir_ + "/viwidd.textproto";
    std::ofstream(path) << config_text_;
    args.push_back("--config=" + path);
  }
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  SpawnOptions options;
  options.env = env;
  options.run_as = run_as_;
  if (run_as_) {
    const std::string cmd = "chown -R " + std::to_string(run_as_->first) + ":" +
                            std::to_string(run_as_->second) + " '" + dir_ + "'";
    if (std::system(cmd.c_str()) != 0) {
      *error = "cannot hand " + dir_ + " to the daemon's user";
      return false;
    }
  }
  int pipe_fds[2] = {-1, -1};
  if (log_through_pipe_) {
    if (pipe2(pipe_fds, O_CLOEXEC) != 0) {
      *error = "pipe failed";
      return false;
    }
    options.output_fd = pipe_fds[1];
  }
  pid_ = Spawn(args, dir_ + "/viwidd.log", options);
  if (pipe_fds[1] >= 0) {
    close(pipe_fds[1]);
    // Copies until the daemon (the only writer left) is gone.
    log_copier_ = std::thread([read_fd = pipe_fds[0], path = dir_ + "/viwidd.log"] {
      const int out = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
      char buf[4096];
      ssize_t n;
      while ((n = read(read_fd, buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR)) {
        if (n > 0 && out >= 0 && write(out, buf, static_cast<size_t>(n)) != n) break;
      }
      if (out >= 0) close(out);
      close(read_fd);
    });
  }
  if (pid_ <= 0) {
    *error = "fork failed";
    Reaped();
    return false;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      Reaped();
      *error = "viwidd exited during start (status " + std::to_string(status) + "):\n" + Log();
      return false;
    }
    if (ready_probe_) {
      if (ready_probe_()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    v1::Request req;
    req.mutable_status();
    if (Request(req, std::chrono::milliseconds(300))) return true;
  }
  *error = "viwidd did not answer on its control socket:\n" + Log();
  Kill9();
  return false;
}

int DaemonProcess::RunToCompletion(const std::vector<std::string>& args, std::string* output) {
  char tmpl[] = "/tmp/viwidd-run-XXXXXX";
  const int fd = mkstemp(tmpl);
  if (fd < 0) return -1;
  close(fd);
  const pid_t pid = Spawn(args, tmpl);
  int status = 0;
  waitpid(pid, &status, 0);
  *output = ReadFile(tmpl);
  unlink(tmpl);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Sanitizer builds run several times slower (deploy/test-reliability.sh sets
// VIWID_TEST_TIMEOUT_SCALE); the normal suite keeps the exact budgets.
static int TimeoutScale() {
  const char* s = std::getenv("VIWID_TEST_TIMEOUT_SCALE");
  const int scale = s ? std::atoi(s) : 1;
  return scale >= 1 ? scale : 1;
}

int DaemonProcess::Terminate(std::chrono::milliseconds timeout, double* seconds) {
  if (pid_ <= 0) return -1;
  timeout *= TimeoutScale();
  const auto t0 = std::chrono::steady_clock::now();
  kill(pid_, SIGTERM);
  while (std::chrono::steady_clock::now() - t0 < timeout) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      Reaped();
      if (seconds) {
        *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (code != 0) PrintLogTail("viwidd exited with status " + std::to_string(code));
      return code;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  Kill9();
  PrintLogTail("viwidd did not exit within " + std::to_string(timeout.count()) + " ms of SIGTERM");
  return -1;
}

void DaemonProcess::PrintLogTail(const std::string& why) const {
  // A daemon that ended badly in CI leaves nothing else behind: its
  // directory (and log) goes with this object.
  const std::string log = Log();
  size_t start = log.size();
  for (int lines = 0; lines <= 60 && start > 0;) {
    if (log[--start] == '\n') ++lines;
  }
  std::cerr << why << "; the end of its log:\n" << log.substr(start) << std::endl;
}

void DaemonProcess::Kill9() {
  if (pid_ <= 0) return;
  kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  Reaped();
}

void DaemonProcess::Reaped() {
  pid_ = -1;
  if (log_copier_.joinable()) log_copier_.join();
}

bool DaemonProcess::SetRunningFileSizeLimit(rlim_t bytes) {
  if (pid_ <= 0) return false;
  rlimit lim{};
  if (prlimit(pid_, RLIMIT_FSIZE, nullptr, &lim) != 0) return false;
  lim.rlim_cur = bytes;
  return prlimit(pid_, RLIMIT_FSIZE, &lim, nullptr) == 0;
}

std::string DaemonProcess::Log() const { return ReadFile(dir_ + "/viwidd.log"); }

bool DaemonProcess::WaitForLog(const std::string& needle, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  do {
    if (Log().find(needle) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } while (std::chrono::steady_clock::now() < deadline);
  return false;
}

std::optional<v1::Reply> DaemonProcess::Request(const v1::Request& req,
                                                std::chrono::milliseconds timeout) {
  zmq::socket_t s(context_, zmq::socket_type::req);
  s.set(zmq::sockopt::linger, 0);
  s.set(zmq::sockopt::rcvtimeo, static_cast<int>(timeout.count()));
  s.set(zmq::sockopt::sndtimeo, static_cast<int>(timeout.count()));
  try {
    s.connect(control_endpoint());
    std::string bytes;
    req.SerializeToString(&bytes);
    if (!s.send(zmq::buffer(bytes))) return std::nullopt;
    zmq::message_t msg;
    if (!s.recv(msg)) return std::nullopt;
    v1::Reply reply;
    if (!reply.ParseFromArray(msg.data(), static_cast<int>(msg.size()))) return std::nullopt;
    return reply;
  } catch (const zmq::error_t&) {
    return std::nullopt;
  }
}

std::optional<v1::Status> DaemonProcess::Status() {
  v1::Request req;
  req.mutable_status();
  auto reply = Request(req);
  if (!reply || !reply->ok() || !reply->has_status()) return std::nullopt;
  return reply->status();
}

std::optional<v1::ApMap> DaemonProcess::GetMap() {
  v1::Request req;
  req.mutable_get_map();
  auto reply = Request(req);
  if (!reply || !reply->ok() || !reply->has_map()) return std::nullopt;
  return reply->map();
}

Producer::Producer(zmq::context_t& ctx, const std::string& endpoint, int sndhwm)
    : socket_(ctx, zmq::socket_type::push) {
  socket_.set(zmq::sockopt::linger, 2000);
  socket_.set(zmq::sockopt::sndhwm, sndhwm);
  socket_.set(zmq::sockopt::sndtimeo, 2000);
  socket_.connect(endpoint);
}

bool Producer::Send(const v1::Envelope& e) {
  std::string bytes;
  e.SerializeToString(&bytes);
  return SendRaw(bytes);
}

bool Producer::SendRaw(const std::string& bytes) {
  return static_cast<bool>(socket_.send(zmq::buffer(bytes)));
}

bool Producer::SendMultipart(const std::vector<std::string>& frames) {
  for (size_t i = 0; i < frames.size(); ++i) {
    const auto flags = i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none;
    if (!socket_.send(zmq::buffer(frames[i]), flags)) return false;
  }
  return true;
}

Subscriber::Subscriber(zmq::context_t& ctx, const std::string& endpoint,
                       const std::vector<std::string>& topics, int rcvhwm)
    : socket_(ctx, zmq::socket_type::sub) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.set(zmq::sockopt::rcvhwm, rcvhwm);
  for (const auto& t : topics) socket_.set(zmq::sockopt::subscribe, t);
  socket_.connect(endpoint);
}

std::optional<std::pair<std::string, std::string>> Subscriber::Receive(
    std::chrono::milliseconds timeout) {
  zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
  if (zmq::poll(&item, 1, timeout) <= 0) return std::nullopt;
  zmq::message_t topic, payload;
  if (!socket_.recv(topic, zmq::recv_flags::dontwait)) return std::nullopt;
  if (!topic.more() || !socket_.recv(payload, zmq::recv_flags::dontwait)) return std::nullopt;
  return std::make_pair(topic.to_string(), payload.to_string());
}

bool WaitForTopic(Subscriber* sub, const std::string& topic, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto m = sub->Receive(std::chrono::milliseconds(100));
    if (m && m->first == topic) return true;
  }
  return false;
}

std::unique_ptr<Subscriber> StartSubscribed(DaemonProcess* d, const std::string& config_text,
                                            std::vector<std::string> topics, std::string* error) {
  d->SetConfig(config_text);
  if (!d->Start(error)) return nullptr;
  topics.push_back("status");
  auto sub = std::make_unique<Subscriber>(d->context(), d->publish_endpoint(), topics);
  if (!WaitForTopic(sub.get(), "status", std::chrono::seconds(5))) {
    *error = "no status from the daemon";
    return nullptr;
  }
  return sub;
}

bool Replay(Producer* producer, Subscriber* sub, const std::vector<v1::Envelope>& envelopes,
            size_t max_outstanding, std::vector<v1::PoseEstimate>* poses,
            std::chrono::milliseconds tail_timeout) {
  size_t odometry_sent = 0;
  auto take = [&](std::chrono::milliseconds wait) {
    auto m = sub->Receive(wait);
    if (!m || m->first != "pose") return m.has_value();
    v1::PoseEstimate p;
    if (p.ParseFromString(m->second)) poses->push_back(std::move(p));
    return true;
  };
  const size_t base = poses->size();
  for (const auto& e : envelopes) {
    if (!producer->Send(e)) return false;
    if (e.has_odometry()) ++odometry_sent;
    while (take(std::chrono::milliseconds(0))) {
    }
    const auto stall = std::chrono::steady_clock::now() + tail_timeout;
    while (odometry_sent > poses->size() - base + max_outstanding) {
      if (std::chrono::steady_clock::now() > stall) return false;
      take(std::chrono::milliseconds(50));
    }
  }
  const auto deadline = std::chrono::steady_clock::now() + tail_timeout;
  while (poses->size() - base < odometry_sent && std::chrono::steady_clock::now() < deadline) {
    take(std::chrono::milliseconds(50));
  }
  return poses->size() - base == odometry_sent;
}

v1::Envelope OdometryAt(int64_t t_ns, double x, double y, double yaw) {
  v1::Envelope e;
  auto* o = e.mutable_odometry();
  o->set_timestamp_ns(t_ns);
  o->mutable_pose()->mutable_position()->set_x(x);
  o->mutable_pose()->mutable_position()->set_y(y);
  o->mutable_pose()->mutable_orientation()->set_z(std::sin(yaw / 2));
  o->mutable_pose()->mutable_orientation()->set_w(std::cos(yaw / 2));
  o->set_source(v1::ODOMETRY_SOURCE_VIO);
  return e;
}

v1::Envelope BearingAt(int64_t t_ns, const std::string& ap, double azimuth_rad, double rssi_dbm) {
  v1::Envelope e;
  auto* b = e.mutable_bearing();
  b->set_timestamp_ns(t_ns);
  b->set_ap_mac(ap);
  b->set_azimuth_rad(azimuth_rad);
  b->set_rssi_dbm(rssi_dbm);
  return e;
}

int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(a);
  int port = -1;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0) {
    port = ntohs(a.sin_port);
  }
  ::close(fd);
  return port;
}

int CountPositioned(const v1::ApMap& map) {
  int n = 0;
  for (const auto& ap : map.aps()) n += ap.state() != v1::AP_STATE_BUFFERING ? 1 : 0;
  return n;
}

uint64_t MapValue(const google::protobuf::Map<std::string, uint64_t>& m, const std::string& k) {
  auto it = m.find(k);
  return it == m.end() ? 0 : it->second;
}

}  // namespace viwid::daemon::testing
