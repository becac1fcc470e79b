// viwid map [print|export FILE|save [PATH]|load [PATH]]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "viwid/client/control.h"
#include "viwid/tool/ap_map_io.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/daemon_options.h"

namespace viwid::tool {

int CmdMap(int argc, char** argv) {
  ArgParser p("map", "[print | export FILE | save [PATH] | load [PATH]] [--endpoint URL]",
              "The daemon's AP map:\n"
              "  print        print it as a table (the default)\n"
              "  export FILE  write it here as CSV (ap_id,x,y,z) or, for *.json, JSON\n"
              "  save [PATH]  have the daemon write its map file (default: its checkpoint)\n"
              "  load [PATH]  have the daemon replace its map with a map file\n"
              "save/load paths are on the daemon's machine: a file name in its state\n"
              "directory, or an absolute path in a directory its persistence.map_dirs lists.");
  p.AddPositional("action", "print, export, save or load", false);
  p.AddPositional("path", "file for export/save/load", false);
  AddDaemonOptions(p, "the daemon's control endpoint (default: the daemon's default)");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  const std::string action = p.Has("action") ? p.Get("action") : "print";
  client::ControlOptions co;
  co.socket = DaemonSocketOptions(p);
  co.timeout_ms = TimeoutMs(p);
  client::ControlClient control(EndpointOr(p, DaemonEndpoints(p).control), co);
  if (action == "print" || action == "export") {
    if (action == "export" && !p.Has("path")) throw UsageError("export needs a FILE");
    const auto map = control.GetMap();
    if (!map) throw std::runtime_error(map.error());
    if (action == "export") {
      WriteApMap(p.Get("path"), *map);
      std::cout << "wrote " << map->aps_size() << " APs to " << p.Get("path") << "\n";
      return 0;
    }
    std::printf("%-20s %9s %9s %9s %9s %8s  %s\n", "ap_id", "x", "y", "z", "sigma_xy", "obs",
                "state");
    for (const v1::ApEstimate& a : map->aps()) {
      const double sxy = a.covariance_size() == 9
                             ? std::sqrt(std::max(0.0, a.covariance(0) + a.covariance(4)))
                             : 0.0;
      std::printf("%-20s %9.3f %9.3f %9.3f %9.3f %8llu  %s\n", a.ap_mac().c_str(), a.position().x(),
                  a.position().y(), a.position().z(), sxy,
                  static_cast<unsigned long long>(a.observation_count()),
                  v1::ApState_Name(a.state()).c_str());
    }
    std::printf("(%d APs)\n", map->aps_size());
    return 0;
  }
  if (action == "save" || action == "load") {
    // Sent as given: the daemon resolves names in its state directory.
    const std::string path = p.Has("path") ? p.Get("path") : "";
    const auto r = action == "save" ? control.SaveMap(path) : control.LoadMap(path);
    if (!r) throw std::runtime_error(r.error());
    std::cout << (action == "save" ? "saved " : "loaded ") << *r << "\n";
    return 0;
  }
  throw UsageError("unknown action '" + action + "'");
}

}  // namespace viwid::tool
