#include "viwid/daemon/map_path.h"

#include <limits.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>

#include "viwid/daemon/checkpointer.h"

namespace viwid::daemon {
namespace {

std::optional<std::string> RealPath(const std::string& p) {
  char buf[PATH_MAX];
  if (realpath(p.c_str(), buf) == nullptr) return std::nullopt;
  return std::string(buf);
}

bool Within(const std::string& p, const std::string& dir) {
  if (dir == "/") return !p.empty() && p[0] == '/';
  return p == dir || (p.size() > dir.size() && p.compare(0, dir.size(), dir) == 0 &&
                      p[dir.size()] == '/');
}

std::string WithoutTrailingSlashes(std::string p) {
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  return p;
}

std::string Quoted(const std::string& s) { return "'" + s.substr(0, 200) + "'"; }

}  // namespace

bool ResolveMapPath(const std::string& requested, const MapPathRules& rules, std::string* path,
                    MapPathRefusal* refusal) {
  const std::string state_dir = WithoutTrailingSlashes(rules.state_dir);
  if (requested.empty()) {
    *path = state_dir + "/" + kCheckpointFileName;
    return true;
  }
  auto refuse = [&](const char* reason, const std::string& message) {
    refusal->reason = reason;
    refusal->message = "map path " + Quoted(requested) + ": " + message;
    return false;
  };
  if (requested.size() > 4096 || requested.find('\0') != std::string::npos) {
    return refuse("path_invalid", "not a usable file name");
  }
  // Components: no "..", and a file name at the end.
  size_t start = 0;
  std::string last;
  while (start <= requested.size()) {
    const size_t end = std::min(requested.find('/', start), requested.size());
    last = requested.substr(start, end - start);
    if (last == "..") {
      return refuse("path_parent", "'..' is not allowed: name a file in the state directory " +
                                       state_dir);
    }
    start = end + 1;
  }
  if (last.empty() || last == ".") return refuse("path_invalid", "does not end in a file name");

  const bool absolute = requested[0] == '/';
  const std::string candidate = absolute ? requested : state_dir + "/" + requested;
  std::vector<std::string> roots = {state_dir};
  if (absolute) {
    for (const std::string& d : rules.map_dirs) roots.push_back(WithoutTrailingSlashes(d));
  }
  const std::string parent = candidate.substr(0, candidate.rfind('/'));
  const std::string parent_or_root = parent.empty() ? "/" : parent;
  const std::optional<std::string> real_parent = RealPath(parent_or_root);
  const int parent_errno = errno;
  bool named_inside = false;
  for (const std::string& root : roots) {
    if (!Within(parent_or_root, root)) continue;
    named_inside = true;
    if (!real_parent) {
      return refuse("path_invalid", "its directory cannot be resolved: " +
                                        std::string(std::strerror(parent_errno)));
    }
    const std::optional<std::string> real_root = RealPath(root);
    if (!real_root || !Within(*real_parent, *real_root)) continue;
    // The file itself: a symlink must stay inside as well (load_map follows it).
    struct stat st {};
    if (lstat(candidate.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
      const std::optional<std::string> target = RealPath(candidate);
      if (!target || !Within(*target, *real_root)) {
        return refuse("path_symlink", "is a symlink leading out of " + root);
      }
    }
    *path = candidate;
    return true;
  }
  if (named_inside) {
    return refuse("path_symlink", "its directory leads out of " +
                                      (absolute ? std::string("the allowed directories")
                                                : "the state directory " + state_dir) +
                                      " through a symlink");
  }
  std::string allowed = "the state directory " + state_dir;
  for (const std::string& d : rules.map_dirs) allowed += ", " + d;
  return refuse("path_outside",
                "absolute paths must lie in " + allowed +
                    (rules.map_dirs.empty() ? " (persistence.map_dirs lists no other directory)"
                                            : " (persistence.map_dirs)"));
}

}  // namespace viwid::daemon
