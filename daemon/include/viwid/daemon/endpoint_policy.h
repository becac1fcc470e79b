// Which endpoints the daemon may bind, and the filesystem side of ipc://
// endpoints (DESIGN §8: default endpoints are local; TCP beyond loopback needs
// CurveZMQ, issue 7). "Local" is io::IsLocalEndpoint, the rule clients share.
#pragma once

#include <string>

namespace viwid::daemon {

// The bind policy. Only ipc://, inproc:// and tcp:// are bound. Until
// CurveZMQ lands (issue 7), a tcp:// endpoint beyond loopback is refused
// unless allow_insecure_remote is set; *warning then carries the loud line to
// log. Issue 7 turns the refusal into "allowed when a server key and a client
// key directory are configured" (docs/daemon.md, "Security").
bool CheckBindPolicy(const std::string& endpoint, bool allow_insecure_remote,
                     std::string* warning, std::string* error);

// For ipc:// endpoints: creates the socket's directory (mode 0700) when it is
// missing and refuses a path too long for a UNIX socket address. Other
// transports: nothing to do.
bool PrepareIpcEndpoint(const std::string& endpoint, std::string* error);

// mkdir -p; created components get `mode`.
bool MakeDirectories(const std::string& path, unsigned mode, std::string* error);

}  // namespace viwid::daemon
