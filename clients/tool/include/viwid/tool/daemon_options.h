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
// --runtime-dir and --timeout-ms.
void AddDaemonOptions(ArgParser& p, const std::string& endpoint_help);
// The daemon's endpoints: --runtime-dir's or --config's if given, else the
// defaults.
client::Endpoints DaemonEndpoints(const ArgParser& p);
// --endpoint if given, else `fallback` (one of DaemonEndpoints()).
std::string EndpointOr(const ArgParser& p, const std::string& fallback);
client::SocketOptions DaemonSocketOptions(const ArgParser& p);
int TimeoutMs(const ArgParser& p);

// The daemon configuration named by --config (checked as viwidd checks it),
// or the built-in defaults. Throws std::runtime_error naming the problem.
v1::DaemonConfig DaemonConfigOption(const ArgParser& p);

}  // namespace viwid::tool
