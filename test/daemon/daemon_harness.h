// Test harness: runs the real viwidd (fork/exec of the built binary, path from
// the VIWIDD_PATH compile definition) on ipc:// endpoints inside a private
// temporary directory, and talks to it over real ZeroMQ sockets.
#pragma once

#include <sys/resource.h>
#include <sys/types.h>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>
#include <zmq.hpp>

#include "viwid/v1/control.pb.h"
#include "viwid/v1/envelope.pb.h"
#include "viwid/v1/status.pb.h"

namespace viwid::daemon::testing {

class DaemonProcess {
 public:
  DaemonProcess();   // creates the temporary directory
  ~DaemonProcess();  // SIGKILLs a running daemon, removes the directory

  const std::string& dir() const { return dir_; }
  std::string runtime_dir() const { return dir_ + "/run"; }
  std::string state_dir() const { return dir_ + "/state"; }
  std::string input_endpoint() const { return "ipc://" + runtime_dir() + "/input.sock"; }
  std::string publish_endpoint() const { return "ipc://" + runtime_dir() + "/publish.sock"; }
  std::string control_endpoint() const { return "ipc://" + runtime_dir() + "/control.sock"; }
  std::string checkpoint_path() const { return state_dir() + "/ap_map.bin"; }

  // Text-format DaemonConfig used by the next Start (--config).
  void SetConfig(const std::string& text) { config_text_ = text; }
  // Replaces Start's readiness check (a plain status request on the ipc
  // control socket), e.g. for a control endpoint that needs CurveZMQ keys.
  // The probe must return within a few hundred milliseconds.
  void SetReadyProbe(std::function<bool()> probe) { ready_probe_ = std::move(probe); }

  // Fault injection, for the next Start:
  // - RunAs: the daemon runs as this user and group (the directory is handed
  //   to them), so that file permissions bind it even when the tests run as
  //   root. Needs the privilege to change users.
  void RunAs(uid_t uid, gid_t gid) { run_as_ = std::make_pair(uid, gid); }
  // - LogThroughPipe: the daemon's stderr is a pipe (as to the journal) that
  //   the harness copies to the log file, so a file size limit on the daemon
  //   does not cut its log off.
  void LogThroughPipe() { log_through_pipe_ = true; }
  // Changes the running daemon's RLIMIT_FSIZE soft limit: writes beyond it
  // fail with EFBIG (and raise SIGXFSZ); RLIM_INFINITY lifts it. False with
  // errno when prlimit refuses.
  bool SetRunningFileSizeLimit(rlim_t bytes);

  // Starts viwidd and waits until its control socket answers a status request
  // (or the ready probe says so).
  // False (with the log in *error) when it exits or does not answer in time.
  // `env` entries ("NAME=value") are added to the daemon's environment.
  bool Start(std::string* error, const std::vector<std::string>& extra_args = {},
             const std::vector<std::string>& env = {});
  // Runs viwidd with these arguments to completion; returns its exit status
  // and its combined output.
  static int RunToCompletion(const std::vector<std::string>& args, std::string* output);

  // SIGTERM, then waits up to `timeout` (times $VIWID_TEST_TIMEOUT_SCALE). Returns the exit status
  // (or -1 if it did not exit in time; it is then SIGKILLed) and the time it took.
  int Terminate(std::chrono::milliseconds timeout, double* seconds = nullptr);
  void Kill9();
  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  std::string Log() const;
  // Writes `why` and the last 60 lines of the log to stderr (Terminate does
  // when the daemon exits badly or not at all).
  void PrintLogTail(const std::string& why) const;
  // Polls the log until it contains `needle` or the timeout passes.
  bool WaitForLog(const std::string& needle, std::chrono::milliseconds timeout) const;

  // Control requests (a fresh REQ socket each time, so a lost reply never
  // wedges the next request).
  std::optional<v1::Reply> Request(const v1::Request& req,
                                   std::chrono::milliseconds timeout = std::chrono::seconds(3));
  std::optional<v1::Status> Status();
  std::optional<v1::ApMap> GetMap();

  zmq::context_t& context() { return context_; }

 private:
  void Reaped();  // the process is gone: finish its log

  std::string dir_;
  std::string config_text_;
  std::function<bool()> ready_probe_;
  std::optional<std::pair<uid_t, gid_t>> run_as_;
  bool log_through_pipe_ = false;
  std::thread log_copier_;  // pipe -> log file, when the log goes through a pipe
  pid_t pid_ = -1;
  zmq::context_t context_;
};

// PUSH to the daemon's input.
class Producer {
 public:
  Producer(zmq::context_t& ctx, const std::string& endpoint, int sndhwm = 100000);
  bool Send(const v1::Envelope& e);
  bool SendRaw(const std::string& bytes);
  bool SendMultipart(const std::vector<std::string>& frames);

 private:
  zmq::socket_t socket_;
};

// SUB to some of the daemon's topics.
class Subscriber {
 public:
  Subscriber(zmq::context_t& ctx, const std::string& endpoint,
             const std::vector<std::string>& topics, int rcvhwm = 100000);
  // One [topic, payload] message, or nullopt after `timeout`.
  std::optional<std::pair<std::string, std::string>> Receive(std::chrono::milliseconds timeout);
  zmq::socket_t& socket() { return socket_; }

 private:
  zmq::socket_t socket_;
};

// Waits until the subscription is live: keeps polling until a message of
// `topic` (e.g. the 1 Hz "status") arrives, or `timeout` passes.
bool WaitForTopic(Subscriber* sub, const std::string& topic, std::chrono::milliseconds timeout);

// Starts `d` with `config_text` and subscribes to `topics` plus "status";
// returns the subscriber once the first status arrived (the subscription is
// live), or nullptr with the reason in *error.
std::unique_ptr<Subscriber> StartSubscribed(DaemonProcess* d, const std::string& config_text,
                                            std::vector<std::string> topics, std::string* error);

// Sends `envelopes` in order as fast as the daemon takes them: never more
// than `max_outstanding` odometry messages ahead of the poses received on
// `sub` (subscribed to "pose"), so nothing is dropped. Collects every pose
// (also those of the last messages, waiting up to `tail_timeout`).
bool Replay(Producer* producer, Subscriber* sub, const std::vector<v1::Envelope>& envelopes,
            size_t max_outstanding, std::vector<v1::PoseEstimate>* poses,
            std::chrono::milliseconds tail_timeout = std::chrono::seconds(20));

// Envelopes for tests.
v1::Envelope OdometryAt(int64_t t_ns, double x, double y, double yaw);
v1::Envelope BearingAt(int64_t t_ns, const std::string& ap, double azimuth_rad,
                       double rssi_dbm = -50.0);

// Polls status until pred(status) holds or the timeout passes; returns the
// last status seen.
template <typename Pred>
std::optional<v1::Status> WaitForStatus(DaemonProcess* d, Pred pred,
                                        std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::optional<v1::Status> last;
  while (std::chrono::steady_clock::now() < deadline) {
    last = d->Status();
    if (last && pred(*last)) return last;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return last;
}

// A TCP port on 127.0.0.1 nobody listens on right now (bound to port 0, then
// released): for tests that need TCP endpoints.
int FreePort();
// APs with a position (not AP_STATE_BUFFERING): what checkpoints hold.
int CountPositioned(const v1::ApMap& map);

uint64_t MapValue(const google::protobuf::Map<std::string, uint64_t>& m, const std::string& k);

}  // namespace viwid::daemon::testing
