// Where the control socket's save_map / load_map may read and write
// (docs/daemon.md, "Control"). A client that may send requests — a local
// user, or a remote one with a CurveZMQ key — must not make the daemon, which
// may run as root, create or read files outside its own state:
//
//   ""              the checkpoint (<state_dir>/ap_map.bin)
//   "NAME", "a/b"   a file inside the state directory
//   "/abs/path"     only inside the state directory or a directory listed in
//                   persistence.map_dirs (none by default)
//
// Refused, each with its own reason: a ".." component, an absolute path
// elsewhere, a path whose directory or file (a symlink) resolves outside the
// directory it names. Whoever can plant a symlink inside the state directory
// between this check and the open is the daemon's user already.
#pragma once

#include <string>
#include <vector>

namespace viwid::daemon {

struct MapPathRules {
  std::string state_dir;
  std::vector<std::string> map_dirs;  // persistence.map_dirs
};

struct MapPathRefusal {
  std::string reason;   // counted as rejected "control/<reason>"
  std::string message;  // the reply's error: names the rule
};

// True and *path (the file to use, as named: not the resolved target) when
// `requested` is allowed; else false and *refusal.
bool ResolveMapPath(const std::string& requested, const MapPathRules& rules, std::string* path,
                    MapPathRefusal* refusal);

}  // namespace viwid::daemon
