#include "control_loop.h"

#include <glog/logging.h>

#include "status_builder.h"
#include "viwid/daemon/endpoint_policy.h"
#include "viwid/v1/control.pb.h"

namespace viwid::daemon {

namespace {

constexpr auto kPollTimeout = std::chrono::milliseconds(100);

class Control {
 public:
  Control(Runtime* rt, zmq::socket_t socket, const ControlOptions& options)
      : rt_(rt), socket_(std::move(socket)), options_(options) {}

  void Run() {
    NameThisThread("viwid-control");
    while (!rt_->stop_control.load()) {
      rt_->shared.Beat(Worker::kControl);
      zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
      try {
        zmq::poll(&item, 1, kPollTimeout);
        if ((item.revents & ZMQ_POLLIN) != 0) HandleOne();
      } catch (const zmq::error_t& e) {
        if (e.num() != EINTR) LOG(ERROR) << "control: " << e.what();
      }
    }
  }

 private:
  void HandleOne() {
    zmq::message_t msg;
    if (!socket_.recv(msg, zmq::recv_flags::dontwait)) return;
    // REP must answer once per request; extra frames are read and ignored.
    bool multipart = msg.more();
    while (socket_.get(zmq::sockopt::rcvmore) != 0) {
      zmq::message_t part;
      if (!socket_.recv(part, zmq::recv_flags::dontwait)) break;
    }
    v1::Request req;
    v1::Reply reply;
    if (multipart) {
      Refuse("multipart", "a request is a single frame", &reply);
    } else if (msg.size() > options_.max_request_bytes) {
      Refuse("too_large", "request larger than " + std::to_string(options_.max_request_bytes) +
                              " bytes", &reply);
    } else if (!req.ParseFromArray(msg.data(), static_cast<int>(msg.size()))) {
      Refuse("parse_error", "not a viwid.v1.Request", &reply);
    } else {
      reply.set_request_id(req.request_id());
      Dispatch(req, &reply);
    }
    std::string bytes;
    reply.SerializeToString(&bytes);
    if (!socket_.send(zmq::buffer(bytes), zmq::send_flags::dontwait)) {
      rt_->counters.dropped.Add("control_reply");
    }
  }

  void Refuse(const std::string& reason, const std::string& what, v1::Reply* reply) {
    rt_->counters.rejected.Add("control/" + reason);
    rt_->reject_log.Log("control/" + reason, what);
    reply->set_ok(false);
    reply->set_error(what);
  }

  void Dispatch(const v1::Request& req, v1::Reply* reply) {
    switch (req.command_case()) {
      case v1::Request::kStatus:
        Count("status");
        *reply->mutable_status() = BuildStatus(*rt_);
        reply->set_ok(true);
        return;
      case v1::Request::kGetMap:
        Count("get_map");
        *reply->mutable_map() = *rt_->shared.Map();
        reply->set_ok(true);
        return;
      case v1::Request::kSaveMap:
        Count("save_map");
        SaveMap(req.save_map().path(), reply);
        return;
      case v1::Request::kLoadMap:
        Count("load_map");
        LoadMap(req.load_map().path(), reply);
        return;
      case v1::Request::kReset: {
        Count("reset");
        auto cmd = std::make_shared<Command>(Command::Kind::kReset);
        cmd->keep_map = req.reset().keep_map();
        if (RunOnEstimator(cmd, reply)) reply->set_ok(true);
        return;
      }
      default:
        Refuse("unknown_command", "the request names no command this daemon knows", reply);
        return;
    }
  }

  // The file of a save/load request: map_path.h's rules, else refused.
  bool ResolvePath(const std::string& requested, std::string* path, v1::Reply* reply) {
    MapPathRefusal refusal;
    if (ResolveMapPath(requested, options_.map_paths, path, &refusal)) return true;
    Refuse(refusal.reason, refusal.message, reply);
    return false;
  }

  void SaveMap(const std::string& requested, v1::Reply* reply) {
    // The state directory is the daemon's own: made if a save comes before
    // the first checkpoint did (a failure shows in the resolution's error).
    std::string ignored;
    MakeDirectories(options_.map_paths.state_dir, 0700, &ignored);
    std::string path;
    if (!ResolvePath(requested, &path, reply)) return;
    // The estimator hands over its current map; the file is written here, so
    // fsync never stalls estimation.
    auto cmd = std::make_shared<Command>(Command::Kind::kSnapshotMap);
    if (!RunOnEstimator(cmd, reply)) return;
    std::string error;
    if (!Checkpointer::Save(path, *cmd->result_map(), &error)) {
      reply->set_ok(false);
      reply->set_error(error);
      return;
    }
    LOG(INFO) << "control: saved " << cmd->result_map()->aps_size() << " APs to " << path;
    reply->set_ok(true);
    reply->set_path(path);
  }

  void LoadMap(const std::string& requested, v1::Reply* reply) {
    std::string path;
    if (!ResolvePath(requested, &path, reply)) return;
    // Read and check the file here; only the validated APs go to the estimator.
    auto cmd = std::make_shared<Command>(Command::Kind::kLoadMap);
    std::string error;
    if (!Checkpointer::Load(path, options_.max_aps, &cmd->aps, &error)) {
      reply->set_ok(false);
      reply->set_error(error);
      return;
    }
    if (!RunOnEstimator(cmd, reply)) return;
    reply->set_ok(true);
    reply->set_path(path);
  }

  bool RunOnEstimator(const std::shared_ptr<Command>& cmd, v1::Reply* reply) {
    if (!rt_->commands.TryPush(cmd)) {
      reply->set_ok(false);
      reply->set_error("too many pending control commands; try again");
      rt_->counters.dropped.Add("commands");
      return false;
    }
    std::string why;
    if (!cmd->Wait(options_.command_timeout, &why)) {
      rt_->counters.other.Add("control/timeouts");
      reply->set_ok(false);
      reply->set_error(why);
      return false;
    }
    const std::string error = cmd->result_error();
    if (!error.empty()) {
      reply->set_ok(false);
      reply->set_error(error);
      return false;
    }
    return true;
  }

  void Count(const char* what) { rt_->counters.other.Add(std::string("control/") + what); }

  Runtime* rt_;
  zmq::socket_t socket_;
  const ControlOptions options_;
};

}  // namespace

void RunControl(Runtime* rt, zmq::socket_t socket, const ControlOptions& options) {
  Control c(rt, std::move(socket), options);
  c.Run();
}

}  // namespace viwid::daemon
