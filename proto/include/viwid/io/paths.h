// Where things live: the daemon's ZeroMQ endpoints and its state directory.
// The daemon and every client apply the same rules (config.proto), so both
// sides agree without configuration.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "viwid/v1/config.pb.h"

namespace viwid::io {

// The parts of the process environment the rules read. Tests fill it by hand;
// everyone else uses FromProcess().
struct PathEnvironment {
  std::string runtime_directory;  // $RUNTIME_DIRECTORY (systemd RuntimeDirectory=), first entry
  std::string xdg_runtime_dir;    // $XDG_RUNTIME_DIR
  std::string state_directory;    // $STATE_DIRECTORY (systemd StateDirectory=), first entry
  std::string home;               // $HOME
  uint32_t uid = 0;               // getuid()

  static PathEnvironment FromProcess();
};

struct ResolvedEndpoints {
  std::string runtime_dir;  // the directory of the default ipc:// sockets
  std::string input;        // PULL: sensor envelopes in
  std::string publish;      // PUB: topics out
  std::string control;      // REP: requests
};

// The runtime directory: `runtime_dir` if set, else $RUNTIME_DIRECTORY, else
// $XDG_RUNTIME_DIR/viwid, else /tmp/viwid-<uid>. Empty variables count as unset.
std::string ResolveRuntimeDir(const v1::EndpointConfig& config, const PathEnvironment& env);

// Each empty endpoint becomes ipc://<runtime_dir>/<name>.sock with name
// "input", "publish" or "control"; set endpoints are kept as they are.
ResolvedEndpoints ResolveEndpoints(const v1::EndpointConfig& config, const PathEnvironment& env);
ResolvedEndpoints ResolveEndpoints(const v1::EndpointConfig& config);  // process environment

// The state directory (AP map checkpoint): `state_dir` if set, else
// $STATE_DIRECTORY, else $HOME/.local/state/viwid, else /tmp/viwid-<uid>/state.
std::string ResolveStateDir(const v1::PersistenceConfig& config, const PathEnvironment& env);

// True when an endpoint cannot be reached from another machine: ipc://,
// inproc://, and tcp:// bound to a loopback address (127.x.y.z, localhost,
// [::1]). Anything else — a wildcard (*), an interface name, another address,
// another transport, or anything this function cannot parse — is remote,
// which under DESIGN §8 requires CurveZMQ.
bool IsLocalEndpoint(std::string_view endpoint);

}  // namespace viwid::io
