// viwidd: the viwid daemon. Reads its configuration (protobuf text format),
// binds its three ZeroMQ endpoints, and runs until SIGTERM or SIGINT.
#include <signal.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "viwid/daemon/daemon.h"
#include "viwid/io/config.h"
#include "viwid/io/paths.h"
#include "viwid/io/version.h"

DEFINE_string(config, "",
              "Configuration file (protobuf text format, viwid.v1.DaemonConfig). Every field "
              "has a default, so the daemon runs without one. Conventionally "
              "/etc/viwid/viwidd.textproto.");
DEFINE_string(state_dir, "",
              "Overrides persistence.state_dir: where the AP map checkpoint lives. Default: "
              "$STATE_DIRECTORY, else ~/.local/state/viwid.");
DEFINE_string(runtime_dir, "",
              "Overrides endpoints.runtime_dir: the directory of the default ipc:// sockets. "
              "Default: $RUNTIME_DIRECTORY, else $XDG_RUNTIME_DIR/viwid, else /tmp/viwid-<uid>.");
DEFINE_string(input, "", "Overrides endpoints.input (PULL, sensor envelopes in).");
DEFINE_string(publish, "", "Overrides endpoints.publish (PUB, topics out).");
DEFINE_string(control, "", "Overrides endpoints.control (REP, control requests).");
DEFINE_bool(print_config, false,
            "Print the effective configuration (every field, defaults included) and the "
            "resolved endpoints, then exit.");

namespace {

constexpr char kUsage[] =
    "viwid daemon: fuses WiFi bearings (from CSI) with odometry and publishes "
    "drift-corrected poses and an AP map over ZeroMQ.\n\n"
    "  viwidd [--config FILE] [--state_dir DIR] [--runtime_dir DIR]\n"
    "         [--input EP] [--publish EP] [--control EP] [--print_config]\n\n"
    "Endpoints default to ipc://<runtime_dir>/{input,publish,control}.sock. Stops on "
    "SIGTERM/SIGINT (drains, saves the AP map). Logs go to stderr (glog; --v=N for more). "
    "See docs/daemon.md.";

// --help: the usage text and viwidd's own flags (gflags' default --help would
// list every linked library's flags and exit with status 1). --helpfull
// still shows them all.
void PrintHelp() {
  std::cout << gflags::ProgramUsage() << "\n\nFlags:\n";
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  for (const auto& f : flags) {
    if (f.filename.find("daemon/src/main.cc") == std::string::npos) continue;
    std::cout << "  --" << f.name << " (" << f.type << ", default \"" << f.default_value
              << "\")\n      " << f.description << "\n";
  }
  std::cout << "  --version\n      Print the version and exit.\n"
               "  --helpfull\n      Every flag, including logging (glog: --v, --logtostderr, "
               "--minloglevel, ...).\n";
}

int Fail(const std::string& message) {
  LOG(ERROR) << message;
  std::cerr << "viwidd: " << message << std::endl;
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  FLAGS_logtostderr = true;  // a daemon under systemd logs to the journal via stderr
  gflags::SetUsageMessage(kUsage);
  gflags::SetVersionString(viwid::io::Version());
  gflags::ParseCommandLineNonHelpFlags(&argc, &argv, true);
  std::string help;
  if (gflags::GetCommandLineOption("help", &help) && help == "true") {
    PrintHelp();
    return 0;
  }
  gflags::HandleCommandLineHelpFlags();  // --version, --helpfull, ...
  google::InitGoogleLogging(argv[0]);
  if (argc > 1) return Fail(std::string("unexpected argument '") + argv[1] + "' (see --help)");

  viwid::v1::DaemonConfig config = viwid::io::DefaultDaemonConfig();
  std::string error;
  if (!FLAGS_config.empty() && !viwid::io::LoadDaemonConfig(FLAGS_config, &config, &error)) {
    return Fail("configuration: " + error);
  }
  auto* ep = config.mutable_endpoints();
  if (!FLAGS_runtime_dir.empty()) ep->set_runtime_dir(FLAGS_runtime_dir);
  if (!FLAGS_input.empty()) ep->set_input(FLAGS_input);
  if (!FLAGS_publish.empty()) ep->set_publish(FLAGS_publish);
  if (!FLAGS_control.empty()) ep->set_control(FLAGS_control);
  if (!FLAGS_state_dir.empty()) config.mutable_persistence()->set_state_dir(FLAGS_state_dir);
  if (!viwid::io::CheckDaemonConfig(config, &error)) return Fail("configuration: " + error);

  const auto env = viwid::io::PathEnvironment::FromProcess();
  const viwid::io::ResolvedEndpoints endpoints =
      viwid::io::ResolveEndpoints(config.endpoints(), env);
  const std::string state_dir = viwid::io::ResolveStateDir(config.persistence(), env);
  if (FLAGS_print_config) {
    std::cout << viwid::io::ConfigToText(config) << "# resolved: input " << endpoints.input
              << "\n# resolved: publish " << endpoints.publish << "\n# resolved: control "
              << endpoints.control << "\n# resolved: state_dir " << state_dir << std::endl;
    return 0;
  }

  // Signals are taken synchronously by this thread (sigtimedwait); every
  // worker thread inherits the blocked mask, so no handler runs anywhere.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);
  // A file size limit (RLIMIT_FSIZE) must fail the checkpoint write with
  // EFBIG, which the checkpointer reports and retries, not kill the daemon.
  ::signal(SIGXFSZ, SIG_IGN);

  LOG(INFO) << "viwidd " << viwid::io::Version() << " starting"
            << (FLAGS_config.empty() ? " with the default configuration"
                                     : " with " + FLAGS_config);
  auto daemon = viwid::daemon::Daemon::Create(config, endpoints, state_dir, &error);
  if (!daemon) return Fail("configuration: " + error);
  if (!daemon->Start(&error)) return Fail(error);

  while (true) {
    const timespec tick{0, 100 * 1000 * 1000};
    siginfo_t info{};
    const int sig = sigtimedwait(&signals, &info, &tick);
    if (sig == SIGTERM || sig == SIGINT) {
      LOG(INFO) << "received " << (sig == SIGTERM ? "SIGTERM" : "SIGINT") << "; shutting down";
      break;
    }
    if (sig == SIGHUP) {
      LOG(WARNING) << "SIGHUP: configuration reload is not supported; restart viwidd to apply "
                      "a changed configuration";
    }
    daemon->Tick();
  }
  if (!daemon->Stop()) {
    // A worker is still busy (see Daemon::Stop); the map is saved, so end
    // the process now rather than wait for it or destroy state it uses.
    google::FlushLogFiles(google::GLOG_INFO);
    std::fflush(nullptr);
    std::_Exit(0);
  }
  return 0;
}
