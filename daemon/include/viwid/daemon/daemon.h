// viwidd's runtime: three ZeroMQ sockets, four worker threads, the bounded
// queues between them, the AP map checkpoint, and systemd notification
// (docs/daemon.md describes the design). The supervising thread (main) calls
// Start(), then Tick() every ~100 ms until a signal, then Stop().
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "viwid/io/paths.h"
#include "viwid/v1/config.pb.h"
#include "viwid/v1/status.pb.h"

namespace viwid::daemon {

class Daemon {
 public:
  // `config` must have passed io::CheckDaemonConfig; endpoints and the state
  // directory are already resolved (io::ResolveEndpoints / ResolveStateDir).
  // Builds the pipeline (a configuration error is reported here).
  static std::unique_ptr<Daemon> Create(const v1::DaemonConfig& config,
                                        const io::ResolvedEndpoints& endpoints,
                                        const std::string& state_dir, std::string* error);
  ~Daemon();  // Stop()s if still running
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Checks and binds the three endpoints (an error names the endpoint and the
  // errno text), loads the checkpoint, starts the threads and reports READY=1.
  bool Start(std::string* error);
  // The supervisor's periodic duties: checkpoint when due, watchdog ping while
  // every thread is alive.
  void Tick();
  // Orderly shutdown: stop ingest and control, drain the estimator within a
  // bound, flush, publish the last messages, write the final checkpoint,
  // close the sockets. Idempotent. Returns false when the estimator thread
  // did not finish within `budget` (one update ran longer): the final
  // checkpoint is then written from the latest map snapshot and the worker
  // threads are left running, so the caller must end the process at once
  // (std::_Exit) instead of destroying the Daemon.
  bool Stop(std::chrono::milliseconds budget = std::chrono::milliseconds(1500));

  v1::Status Status() const;

 private:
  class Impl;
  explicit Daemon(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace viwid::daemon
