#include "viwid/daemon/daemon.h"

#include <glog/logging.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>
#include <zmq.hpp>

#include "control_loop.h"
#include "estimator_loop.h"
#include "ingest_loop.h"
#include "publisher_loop.h"
#include "runtime.h"
#include "status_builder.h"
#include "viwid/daemon/checkpointer.h"
#include "viwid/daemon/endpoint_policy.h"
#include "viwid/daemon/notifier.h"
#include "viwid/daemon/pipeline.h"
#include "viwid/daemon/translate.h"
#include "viwid/daemon/zap_protocol.h"
#include "viwid/io/curve_keys.h"
#include "zap_handler.h"

namespace viwid::daemon {

namespace {

// Messages above max_message_bytes are counted as too_large by the ingest
// thread; far larger ones make libzmq drop the connection before they are
// ever buffered whole (ZMQ_MAXMSGSIZE), which bounds memory per message.
int64_t HardMessageLimit(uint32_t max_message_bytes) {
  return 4 * static_cast<int64_t>(max_message_bytes) + 65536;
}

// Bytes the ingest queue may hold: room for floods of normal CSI packets
// (~8 kB each), far below the memory target.
size_t IngestQueueBytes(uint32_t max_message_bytes) {
  return std::max<size_t>(16u << 20, 4 * static_cast<size_t>(max_message_bytes));
}

int64_t UnixNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// ZMQ_ZAP_ENFORCE_DOMAIN, a draft option of libzmq (zmq.h declares it only
// under ZMQ_BUILD_DRAFT_API; Debian's libzmq5 accepts it).
constexpr int kZmqZapEnforceDomain = 93;

std::chrono::steady_clock::duration Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

}  // namespace

class Daemon::Impl {
 public:
  Impl(const v1::DaemonConfig& config, const io::ResolvedEndpoints& endpoints,
       const std::string& state_dir)
      : endpoints_(endpoints),
        rt_(config, config.limits().queue_capacity(),
            IngestQueueBytes(config.limits().max_message_bytes()),
            config.limits().log_reject_interval_s()),
        checkpointer_(state_dir, config.estimator().max_aps(), &rt_.counters.other) {
    PersistenceHealth h;
    h.state_dir = state_dir;
    rt_.shared.SetPersistence(h);
  }

  bool Init(std::string* error) {
    PipelineOptions options;
    if (!MakePipelineOptions(rt_.config, &options, error)) return false;
    pipeline_ = Pipeline::Create(options, &rt_.counters, error);
    return pipeline_ != nullptr;
  }

  bool Start(std::string* error) {
    try {
      // The ZAP handler is bound first: libzmq consults it for every CURVE
      // handshake on the sockets Bind() makes CURVE servers.
      if (!SetUpCurve(error) || !Bind(&input_, ZMQ_PULL, endpoints_.input, "input", error) ||
          !Bind(&publish_, ZMQ_PUB, endpoints_.publish, "publish", error) ||
          !Bind(&control_, ZMQ_REP, endpoints_.control, "control", error)) {
        return false;
      }
    } catch (const zmq::error_t& e) {
      *error = std::string("ZeroMQ: ") + e.what();
      return false;
    }
    std::fill(server_secret_.begin(), server_secret_.end(), '\0');  // libzmq has its copy
    if (zap_) zap_->Start();
    LoadCheckpoint();  // also seeds the map and estimator snapshots status reports

    for (int w = 0; w < static_cast<int>(Worker::kCount); ++w) {
      rt_.shared.Beat(static_cast<Worker>(w));
    }
    EstimatorLoopOptions eopt;
    eopt.map_interval_s = rt_.config.publish().map_interval_s();
    ControlOptions copt;
    copt.max_aps = rt_.config.estimator().max_aps();
    copt.map_paths.state_dir = checkpointer_.state_dir();
    for (const std::string& dir : rt_.config.persistence().map_dirs()) {
      copt.map_paths.map_dirs.push_back(dir);
    }
    ingest_thread_ = std::thread(RunIngest, &rt_, std::move(input_));
    estimator_thread_ = std::thread(RunEstimator, &rt_, std::move(pipeline_), eopt);
    publisher_thread_ = std::thread(RunPublisher, &rt_, std::move(publish_));
    control_thread_ = std::thread(RunControl, &rt_, std::move(control_), copt);
    running_ = true;

    next_checkpoint_ = std::chrono::steady_clock::now() +
                       Seconds(rt_.config.persistence().checkpoint_interval_s());
    LOG(INFO) << "viwidd ready: input " << endpoints_.input << ", publish " << endpoints_.publish
              << ", control " << endpoints_.control << ", state " << checkpointer_.state_dir();
    notifier_.Ready("ready; input " + endpoints_.input);
    if (notifier_.watchdog_enabled()) {
      LOG(INFO) << "systemd watchdog: ping every " << notifier_.watchdog_period().count() / 1000
                << " ms";
    }
    return true;
  }

  void Tick() {
    if (!running_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_checkpoint_) {
      WriteCheckpoint();
      next_checkpoint_ = now + Seconds(rt_.config.persistence().checkpoint_interval_s());
    }
    if (notifier_.watchdog_enabled() && now >= next_watchdog_) {
      // Ping only while every thread still turns its loop: a wedged thread
      // then lets systemd's watchdog restart the service.
      if (rt_.shared.AllAlive(notifier_.watchdog_timeout())) notifier_.Watchdog();
      next_watchdog_ = now + notifier_.watchdog_period();
    }
    if (now >= next_trim_) {
      TrimHeap();
      next_trim_ = now + std::chrono::seconds(5);
    }
    if (now >= next_status_line_) {
      notifier_.Status(StatusLine(BuildStatus(rt_)));
      next_status_line_ = now + std::chrono::seconds(10);
    }
  }

  bool Stop(std::chrono::milliseconds budget) {
    if (!running_) return clean_;
    running_ = false;
    const auto t0 = std::chrono::steady_clock::now();
    notifier_.Stopping("stopping: draining and saving the AP map");
    LOG(INFO) << "stopping: closing input and control";
    rt_.stop_ingest.store(true);
    rt_.stop_control.store(true);
    ingest_thread_.join();
    control_thread_.join();
    rt_.stop_estimator.store(true);
    // The estimator drains, flushes and takes the final map; a single update
    // that runs long (a huge window) must not hold the process hostage.
    while (!rt_.estimator_done.load() && std::chrono::steady_clock::now() - t0 < budget) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    clean_ = rt_.estimator_done.load();
    if (clean_) {
      estimator_thread_.join();
      rt_.stop_publisher.store(true);
      publisher_thread_.join();
      // Every CURVE socket is closed now: only then may the ZAP handler go.
      if (zap_) zap_->Stop();
    } else {
      LOG(WARNING) << "stopping: the estimator thread is still inside an update after "
                   << budget.count() << " ms; saving the latest map snapshot instead of the "
                   << "final map and exiting without waiting for it";
      rt_.stop_publisher.store(true);
    }
    WriteCheckpoint();
    const v1::Status s = BuildStatus(rt_);
    LOG(INFO) << "stopped in "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
              << " s; " << StatusLine(s);
    if (!clean_) {
      // Leave the threads to the process exit; detaching keeps ~thread quiet
      // should the caller destroy the Daemon anyway.
      estimator_thread_.detach();
      publisher_thread_.detach();
    }
    return clean_;
  }

  v1::Status Status() const { return BuildStatus(rt_); }

 private:
  // CurveZMQ (docs/daemon.md, "Security"): with a server key and an
  // allowed-clients directory configured, every tcp:// endpoint becomes a
  // CURVE server checked by the ZAP handler. Anything wrong with the keys is
  // a start error: a daemon that should be locked must never run open.
  bool SetUpCurve(std::string* error) {
    const auto& e = rt_.config.endpoints();
    security_.allow_insecure_remote = e.allow_insecure_remote();
    security_.curve = !e.curve_secret_key_file().empty();
    if (!security_.curve) return true;
    if (!zmq_has("curve")) {
      *error =
          "CurveZMQ is configured (endpoints.curve_secret_key_file) but this libzmq was built "
          "without CURVE support (zmq_has(\"curve\") is false); install a libzmq with libsodium";
      return false;
    }
    if (!io::ReadCurveKeyFile(e.curve_secret_key_file(), io::KeyFileKind::kSecret, &server_secret_,
                              error)) {
      return false;
    }
    const std::string& dir = e.curve_allowed_clients_dir();
    io::AllowedClientKeys keys;
    if (!io::ReadAllowedClientKeys(dir, &keys, error)) return false;
    if (!keys.problems.empty()) {
      *error = keys.problems.front();
      if (keys.problems.size() > 1) {
        *error += " (and " + std::to_string(keys.problems.size() - 1) + " more bad key files)";
      }
      return false;
    }
    if (keys.name_by_key.empty()) {
      *error = "CurveZMQ allowed clients directory '" + dir +
               "' holds no *.key file, so no client could connect; put the clients' public "
               "keys there (viwid keygen)";
      return false;
    }
    char server_public[41] = {};
    if (zmq_curve_public(server_public, server_secret_.c_str()) != 0) {
      *error = "cannot derive the public key of '" + e.curve_secret_key_file() +
               "': " + zmq_strerror(zmq_errno());
      return false;
    }
    zap_ = std::make_unique<ZapHandler>(context_, dir, &rt_);
    LOG(INFO) << "CurveZMQ on every tcp:// endpoint: server public key " << server_public << ", "
              << keys.name_by_key.size() << " allowed client key(s) in " << dir
              << " (re-read on every connection attempt); ipc:// stays unauthenticated";
    if (e.allow_insecure_remote()) {
      LOG(WARNING) << "endpoints.allow_insecure_remote has no effect: CurveZMQ is configured";
    }
    bool any_tcp = false;
    for (const std::string* ep : {&endpoints_.input, &endpoints_.publish, &endpoints_.control}) {
      any_tcp = any_tcp || ep->rfind("tcp://", 0) == 0;
    }
    if (!any_tcp) {
      LOG(WARNING) << "CurveZMQ keys are configured but no endpoint is tcp://: they protect "
                      "nothing (ipc:// is never authenticated)";
    }
    return true;
  }

  void MakeCurveServer(zmq::socket_t& s, int type, const std::string& endpoint) {
    s.set(zmq::sockopt::curve_server, 1);
    s.set(zmq::sockopt::curve_secretkey, server_secret_);
    s.set(zmq::sockopt::zap_domain, kZapDomain);
    // Fail closed: should no ZAP handler answer (as during shutdown), libzmq
    // then refuses a CURVE client instead of letting it in unchecked.
    const int one = 1;
    if (zmq_setsockopt(s.handle(), kZmqZapEnforceDomain, &one, sizeof(one)) != 0) {
      LOG(INFO) << "this libzmq lacks ZMQ_ZAP_ENFORCE_DOMAIN; the ZAP handler outlives every "
                   "CURVE socket instead";
    }
    // libzmq allows one monitor per socket; the input socket's is the ingest
    // thread's connection monitor, which counts these failures too.
    if (type == ZMQ_PULL) {
      rt_.curve_input_endpoint = endpoint;
    } else {
      zap_->Watch(s, endpoint);
    }
  }

  bool Bind(zmq::socket_t* socket, int type, const std::string& endpoint, const char* role,
            std::string* error) {
    std::string why;
    BindPlan plan;
    if (!CheckBindPolicy(endpoint, security_, &plan, &why)) {
      *error = std::string(role) + " endpoint: " + why;
      return false;
    }
    if (!plan.warning.empty()) LOG(WARNING) << plan.warning;
    if (!PrepareIpcEndpoint(endpoint, &why)) {
      *error = std::string("cannot bind ") + role + " endpoint '" + endpoint + "': " + why;
      return false;
    }
    zmq::socket_t s(context_, type);
    if (plan.curve_server) MakeCurveServer(s, type, endpoint);
    // Never wait on close: undelivered output is worthless after shutdown.
    s.set(zmq::sockopt::linger, 0);
    s.set(zmq::sockopt::ipv6, 1);
    const auto& e = rt_.config.endpoints();
    if (type == ZMQ_PULL) {
      s.set(zmq::sockopt::rcvhwm, std::max(1, e.input_hwm()));
      s.set(zmq::sockopt::maxmsgsize, HardMessageLimit(rt_.config.limits().max_message_bytes()));
    } else if (type == ZMQ_PUB) {
      s.set(zmq::sockopt::sndhwm, std::max(1, e.publish_hwm()));
    } else if (type == ZMQ_REP) {
      s.set(zmq::sockopt::maxmsgsize, int64_t{1} << 20);
    }
    try {
      s.bind(endpoint);
    } catch (const zmq::error_t& ex) {
      *error = std::string("cannot bind ") + role + " endpoint '" + endpoint +
               "': " + zmq_strerror(ex.num());
      return false;
    }
    *socket = std::move(s);
    return true;
  }

  void LoadCheckpoint() {
    for (const std::string& name : checkpointer_.RemoveStaleTemporaries()) {
      LOG(WARNING) << "removed " << checkpointer_.state_dir() << "/" << name
                   << ": the temporary file of a checkpoint write that never finished (the "
                   << "daemon was killed while writing); the last complete checkpoint is used";
    }
    if (!rt_.config.persistence().load_on_start()) {
      LOG(INFO) << "persistence.load_on_start is false: not loading " << checkpointer_.path();
      return;
    }
    MapLoad load = checkpointer_.LoadAtStart(UnixNowNs() / 1000000000);
    switch (load.outcome) {
      case MapLoad::Outcome::kNone:
        LOG(INFO) << load.message;
        break;
      case MapLoad::Outcome::kLoaded:
        LOG(INFO) << load.message << "; relocalizing against them";
        pipeline_->LoadApMap(load.aps);
        break;
      case MapLoad::Outcome::kSetAside: {
        LOG(ERROR) << load.message;
        PersistenceHealth h = rt_.shared.Persistence();
        h.checkpoint_error = "at start: " + load.message;
        rt_.shared.SetPersistence(h);
        break;
      }
    }
    // The first map snapshot (what get_map returns before the first solve).
    auto map = std::make_shared<v1::ApMap>();
    ToProto(load.aps, 0, map.get());
    rt_.shared.SetMap(map);
    // And the matching estimator figures: status must agree with get_map
    // from the first request on, not only after the estimator thread's first
    // snapshot (found under TSan, where that thread starts late).
    EstimatorSnapshot snapshot;
    snapshot.stats = pipeline_->Stats();
    rt_.shared.SetEstimator(snapshot);
  }

  void WriteCheckpoint() {
    const auto map = rt_.shared.Map();
    std::string error;
    PersistenceHealth h = rt_.shared.Persistence();
    if (checkpointer_.Checkpoint(*map, &error)) {
      h.last_checkpoint_unix_ns = UnixNowNs();
      // This also clears a set-aside message from the start: the good file
      // now in place supersedes it (the counter persistence/checkpoint_set_aside stays).
      h.checkpoint_error.clear();
      if (checkpoint_failing_) LOG(INFO) << "checkpoint healthy again: " << checkpointer_.path();
      checkpoint_failing_ = false;
    } else {
      h.checkpoint_error = error;
      // Estimation goes on; the next interval retries. Log on change only.
      if (!checkpoint_failing_ || error != last_checkpoint_error_) {
        LOG(ERROR) << "checkpoint failed (estimation continues, retrying every "
                   << rt_.config.persistence().checkpoint_interval_s() << " s): " << error;
      }
      checkpoint_failing_ = true;
      last_checkpoint_error_ = error;
    }
    rt_.shared.SetPersistence(h);
  }

  const io::ResolvedEndpoints endpoints_;
  Runtime rt_;
  Checkpointer checkpointer_;
  Notifier notifier_;
  zmq::context_t context_{1};
  zmq::socket_t input_, publish_, control_;
  EndpointSecurity security_;
  std::string server_secret_;        // Z85; wiped once the sockets are bound
  std::unique_ptr<ZapHandler> zap_;  // after context_: closed before it
  std::unique_ptr<Pipeline> pipeline_;
  std::thread ingest_thread_, estimator_thread_, publisher_thread_, control_thread_;
  bool running_ = false;
  bool clean_ = true;
  bool checkpoint_failing_ = false;
  std::string last_checkpoint_error_;
  std::chrono::steady_clock::time_point next_checkpoint_{}, next_watchdog_{}, next_status_line_{},
      next_trim_{};
};

std::unique_ptr<Daemon> Daemon::Create(const v1::DaemonConfig& config,
                                       const io::ResolvedEndpoints& endpoints,
                                       const std::string& state_dir, std::string* error) {
  auto impl = std::make_unique<Impl>(config, endpoints, state_dir);
  if (!impl->Init(error)) return nullptr;
  return std::unique_ptr<Daemon>(new Daemon(std::move(impl)));
}

Daemon::Daemon(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Daemon::~Daemon() {
  if (!impl_->Stop(std::chrono::milliseconds(1500))) {
    // Worker threads still run on the runtime state: keep it alive until the
    // process ends (the caller is about to exit anyway).
    static_cast<void>(impl_.release());
  }
}
bool Daemon::Start(std::string* error) { return impl_->Start(error); }
void Daemon::Tick() { impl_->Tick(); }
bool Daemon::Stop(std::chrono::milliseconds budget) { return impl_->Stop(budget); }
v1::Status Daemon::Status() const { return impl_->Status(); }

}  // namespace viwid::daemon
