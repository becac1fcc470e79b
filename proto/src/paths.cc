// Runtime and state directory rules, endpoint defaults, and the loopback test
// behind the daemon's rule that remote endpoints need CurveZMQ.
#include "viwid/io/paths.h"

#include <unistd.h>

#include <cctype>
#include <cstdlib>

namespace viwid::io {
namespace {

std::string Getenv(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

// systemd joins several RuntimeDirectory= / StateDirectory= entries with ':'.
std::string FirstEntry(const std::string& list) { return list.substr(0, list.find(':')); }

std::string TmpDir(uint32_t uid) { return "/tmp/viwid-" + std::to_string(uid); }

std::string IpcEndpoint(const std::string& dir, const char* name) {
  return "ipc://" + dir + "/" + name + ".sock";
}

bool IEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

// A strict dotted quad (four decimal octets 0..255) whose first octet is 127.
// "127.0.0.1.example.com" or "127.1" are not accepted: they are names, or
// forms whose meaning depends on the resolver.
bool IsIpv4Loopback(std::string_view host) {
  int octets = 0;
  size_t i = 0;
  int first = -1;
  while (i <= host.size()) {
    size_t j = i;
    int value = 0;
    while (j < host.size() && j - i < 3 && std::isdigit(static_cast<unsigned char>(host[j]))) {
      value = value * 10 + (host[j] - '0');
      ++j;
    }
    if (j == i || value > 255) return false;
    if (first < 0) first = value;
    ++octets;
    if (j == host.size()) break;
    if (host[j] != '.') return false;
    i = j + 1;
  }
  return octets == 4 && first == 127;
}

}  // namespace

PathEnvironment PathEnvironment::FromProcess() {
  PathEnvironment env;
  env.runtime_directory = FirstEntry(Getenv("RUNTIME_DIRECTORY"));
  env.xdg_runtime_dir = Getenv("XDG_RUNTIME_DIR");
  env.state_directory = FirstEntry(Getenv("STATE_DIRECTORY"));
  env.home = Getenv("HOME");
  env.uid = static_cast<uint32_t>(getuid());
  return env;
}

std::string ResolveRuntimeDir(const v1::EndpointConfig& config, const PathEnvironment& env) {
  if (!config.runtime_dir().empty()) return config.runtime_dir();
  if (!env.runtime_directory.empty()) return FirstEntry(env.runtime_directory);
  if (!env.xdg_runtime_dir.empty()) return env.xdg_runtime_dir + "/viwid";
  return TmpDir(env.uid);
}

ResolvedEndpoints ResolveEndpoints(const v1::EndpointConfig& config, const PathEnvironment& env) {
  ResolvedEndpoints r;
  r.runtime_dir = ResolveRuntimeDir(config, env);
  r.input = config.input().empty() ? IpcEndpoint(r.runtime_dir, "input") : config.input();
  r.publish = config.publish().empty() ? IpcEndpoint(r.runtime_dir, "publish") : config.publish();
  r.control = config.control().empty() ? IpcEndpoint(r.runtime_dir, "control") : config.control();
  return r;
}

ResolvedEndpoints ResolveEndpoints(const v1::EndpointConfig& config) {
  return ResolveEndpoints(config, PathEnvironment::FromProcess());
}

std::string ResolveStateDir(const v1::PersistenceConfig& config, const PathEnvironment& env) {
  if (!config.state_dir().empty()) return config.state_dir();
  if (!env.state_directory.empty()) return FirstEntry(env.state_directory);
  if (!env.home.empty()) return env.home + "/.local/state/viwid";
  return TmpDir(env.uid) + "/state";
}

bool IsLocalEndpoint(std::string_view endpoint) {
  constexpr std::string_view kIpc = "ipc://", kInproc = "inproc://", kTcp = "tcp://";
  if (endpoint.substr(0, kIpc.size()) == kIpc) return true;
  if (endpoint.substr(0, kInproc.size()) == kInproc) return true;
  if (endpoint.substr(0, kTcp.size()) != kTcp) return false;
  std::string_view rest = endpoint.substr(kTcp.size());
  // "source;destination" forms name two addresses; treat them as remote.
  if (rest.find(';') != std::string_view::npos) return false;
  std::string_view host;
  if (!rest.empty() && rest.front() == '[') {
    const size_t close = rest.find(']');
    if (close == std::string_view::npos) return false;
    host = rest.substr(1, close - 1);
    const std::string_view after = rest.substr(close + 1);
    if (!after.empty() && after.front() != ':') return false;
    return host == "::1";
  }
  const size_t colon = rest.rfind(':');
  host = colon == std::string_view::npos ? rest : rest.substr(0, colon);
  return IEquals(host, "localhost") || IsIpv4Loopback(host);
}

}  // namespace viwid::io
