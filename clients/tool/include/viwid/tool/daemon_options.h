// Options every subcommand that talks to a daemon shares: which daemon
// (--endpoint, or the endpoints a daemon started with --config binds, or the
// defaults), and how long to wait.
#pragma once

#include <string>

#include "viwid/client/endpoints.h"
#include "viwid/tool/args.h"
#include "viwid/v1/config.pb.h"

namespace viwid::tool {

// Adds --endpoint (with `endpoint_help` naming which socket), --config,
// --runtime-dir, --timeout-ms, and the CurveZMQ keys --server-key and
// --client-key.
void AddDaemonOptions(ArgParser& p, const std::string& endpoint_help);
// The daemon's endpoints: --runtime-dir's or --config's if given, else the
// defaults.
client::Endpoints DaemonEndpoints(const ArgParser& p);
// --endpoint if given, else `fallback` (one of DaemonEndpoints()).
std::string EndpointOr(const ArgParser& p, const std::string& fallback);
// The sockets' options: CurveZMQ keys from --server-key and --client-key
// (both or neither; UsageError otherwise, std::runtime_error for a bad file).
client::SocketOptions DaemonSocketOptions(const ArgParser& p);
int TimeoutMs(const ArgParser& p);

// The daemon configuration named by --config (checked as viwidd checks it),
// or the built-in defaults. Throws std::runtime_error naming the problem.
v1::DaemonConfig DaemonConfigOption(const ArgParser& p);

}  // namespace viwid::tool
