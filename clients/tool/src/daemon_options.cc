#include "viwid/tool/daemon_options.h"

#include <stdexcept>

#include "viwid/client/curve_keys.h"
#include "viwid/io/config.h"

namespace viwid::tool {

void AddDaemonOptions(ArgParser& p, const std::string& endpoint_help) {
  p.AddOption("endpoint", "URL", endpoint_help);
  p.AddOption("config", "FILE", "the daemon's configuration file: use the endpoints it binds");
  p.AddOption("runtime-dir", "DIR",
              "the daemon's runtime directory (viwidd --runtime_dir): its ipc sockets");
  p.AddOption("timeout-ms", "MS", "how long to wait for the daemon per request", "2000");
  p.AddOption("server-key", "FILE",
              "CurveZMQ: the daemon's public key file (its NAME.key from viwid keygen); "
              "needed for a daemon's tcp:// endpoints when it has keys configured");
  p.AddOption("client-key", "PREFIX",
              "CurveZMQ: this client's key pair PREFIX.secret (+ PREFIX.key), from viwid keygen; "
              "its PREFIX.key must be in the daemon's curve_allowed_clients_dir");
}

client::Endpoints DaemonEndpoints(const ArgParser& p) {
  if (p.Has("config") && p.Has("runtime-dir")) {
    throw UsageError("--config and --runtime-dir exclude each other");
  }
  if (p.Has("runtime-dir")) return client::EndpointsInRuntimeDir(p.Get("runtime-dir"));
  return p.Has("config") ? client::EndpointsFromConfigFile(p.Get("config"))
                         : client::DefaultEndpoints();
}

std::string EndpointOr(const ArgParser& p, const std::string& fallback) {
  return p.Has("endpoint") ? p.Get("endpoint") : fallback;
}

client::SocketOptions DaemonSocketOptions(const ArgParser& p) {
  client::SocketOptions options;
  if (p.Has("server-key") != p.Has("client-key")) {
    throw UsageError("--server-key and --client-key go together (CurveZMQ needs both)");
  }
  if (p.Has("server-key")) {
    options.curve = client::LoadCurveClientKeys(p.Get("server-key"), p.Get("client-key"));
  }
  return options;
}

int TimeoutMs(const ArgParser& p) {
  const int64_t t = p.GetInt("timeout-ms");
  if (t <= 0 || t > 3600000) throw UsageError("--timeout-ms must be in 1..3600000");
  return static_cast<int>(t);
}

v1::DaemonConfig DaemonConfigOption(const ArgParser& p) {
  v1::DaemonConfig config = io::DefaultDaemonConfig();
  std::string error;
  if (p.Has("config") && !io::LoadDaemonConfig(p.Get("config"), &config, &error)) {
    throw std::runtime_error(error);
  }
  if (!io::CheckDaemonConfig(config, &error)) throw std::runtime_error("configuration: " + error);
  return config;
}

}  // namespace viwid::tool
