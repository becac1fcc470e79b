// Which endpoints the daemon may bind, how they are secured, and the
// filesystem side of ipc:// endpoints (DESIGN §8: default endpoints are local;
// TCP beyond loopback needs CurveZMQ). "Local" is io::IsLocalEndpoint, the
// rule clients share.
#pragma once

#include <string>

namespace viwid::daemon {

// What the configuration says about securing endpoints.
struct EndpointSecurity {
  bool curve = false;  // a server key and an allowed-clients directory are configured
  bool allow_insecure_remote = false;
};

// How one endpoint is bound.
struct BindPlan {
  bool curve_server = false;  // make the socket a CURVE server (ZAP-checked)
  std::string warning;        // a loud line to log at start, or ""
};

// The bind policy. Only ipc://, inproc:// and tcp:// are bound. With CurveZMQ
// configured, EVERY tcp:// endpoint (loopback too) is a CURVE server: keys
// configured means authenticated TCP, with no exception to reason about; ipc://
// and inproc:// stay plain (file permissions and the process guard them).
// Without CurveZMQ, a tcp:// endpoint beyond loopback is refused unless
// allow_insecure_remote is set; plan->warning then carries the loud line.
bool CheckBindPolicy(const std::string& endpoint, const EndpointSecurity& security, BindPlan* plan,
                     std::string* error);

// For ipc:// endpoints: creates the socket's directory (mode 0700) when it is
// missing and refuses a path too long for a UNIX socket address. Other
// transports: nothing to do.
bool PrepareIpcEndpoint(const std::string& endpoint, std::string* error);

// mkdir -p; created components get `mode`.
bool MakeDirectories(const std::string& path, unsigned mode, std::string* error);

}  // namespace viwid::daemon
