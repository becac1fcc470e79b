#include "viwid/daemon/endpoint_policy.h"

#include <sys/stat.h>
#include <sys/un.h>

#include <cerrno>
#include <cstring>

#include "viwid/io/paths.h"

namespace viwid::daemon {

namespace {

bool HasPrefix(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

bool CheckBindPolicy(const std::string& endpoint, const EndpointSecurity& security, BindPlan* plan,
                     std::string* error) {
  *plan = BindPlan();
  const bool tcp = HasPrefix(endpoint, "tcp://");
  if (!HasPrefix(endpoint, "ipc://") && !tcp && !HasPrefix(endpoint, "inproc://")) {
    *error = "endpoint '" + endpoint + "': only ipc://, tcp:// and inproc:// are supported";
    return false;
  }
  if (tcp && security.curve) {
    plan->curve_server = true;
    return true;
  }
  if (io::IsLocalEndpoint(endpoint)) return true;
  if (!security.allow_insecure_remote) {
    *error = "refusing to bind '" + endpoint +
             "': TCP beyond loopback needs CurveZMQ authentication, which is not "
             "configured (endpoints.curve_secret_key_file and "
             "endpoints.curve_allowed_clients_dir, keys from `viwid keygen`); or use "
             "ipc:// or tcp://127.0.0.1, or set endpoints.allow_insecure_remote "
             "(unauthenticated, not recommended)";
    return false;
  }
  plan->warning = "INSECURE: binding '" + endpoint +
                  "' beyond loopback WITHOUT authentication or encryption "
                  "(endpoints.allow_insecure_remote is set): anyone who can reach it can "
                  "inject sensor data, read poses and reset the estimator";
  return true;
}

bool MakeDirectories(const std::string& path, unsigned mode, std::string* error) {
  size_t pos = 0;
  while (pos != std::string::npos) {
    pos = path.find('/', pos + 1);
    const std::string partial = path.substr(0, pos);
    if (partial.empty()) continue;
    struct stat st {};
    if (::stat(partial.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode)) {
        *error = "'" + partial + "' exists and is not a directory";
        return false;
      }
      continue;
    }
    if (::mkdir(partial.c_str(), static_cast<mode_t>(mode)) != 0 && errno != EEXIST) {
      *error = "cannot create directory '" + partial + "': " + std::strerror(errno);
      return false;
    }
  }
  return true;
}

bool PrepareIpcEndpoint(const std::string& endpoint, std::string* error) {
  if (!HasPrefix(endpoint, "ipc://")) return true;
  const std::string path = endpoint.substr(6);
  if (path.empty()) {
    *error = "endpoint '" + endpoint + "' has an empty path";
    return false;
  }
  if (path[0] == '@') return true;  // Linux abstract namespace: no file
  constexpr size_t kMaxPath = sizeof(sockaddr_un{}.sun_path) - 1;
  if (path.size() > kMaxPath) {
    *error = "endpoint '" + endpoint + "': path longer than a UNIX socket address allows (" +
             std::to_string(kMaxPath) + " bytes)";
    return false;
  }
  const auto slash = path.rfind('/');
  if (slash == std::string::npos || slash == 0) return true;
  return MakeDirectories(path.substr(0, slash), 0700, error);
}

}  // namespace viwid::daemon
