// viwid run R [--config C] --output EST.tum [--smoothed-output S.tum] [--map-output APS.csv]
#include <sys/stat.h>

#include <cstdio>
#include <iostream>

#include "viwid/tool/ap_map_io.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/daemon_options.h"
#include "viwid/tool/logging.h"
#include "viwid/tool/offline_run.h"
#include "viwid/tool/progress.h"
#include "viwid/tool/turn_report.h"

namespace viwid::tool {
namespace {

void OnProgress(uint64_t done, void* bar) { static_cast<ProgressBar*>(bar)->Update(done, done); }

}  // namespace

int CmdRun(int argc, char** argv) {
  ArgParser p("run",
              "R [--config C] --output EST.tum [--smoothed-output S.tum] "
              "[--map-output APS.csv]",
              "Runs recording R through the daemon's pipeline in this process (no sockets,\n"
              "full speed), with the daemon's configuration file. --output gets the ONLINE\n"
              "estimate: one pose per odometry message, exactly as viwidd would have\n"
              "published it at that moment. --smoothed-output gets the final fixed-lag\n"
              "estimate of every keyframe (its value when it left the window).");
  p.AddPositional("R", "the recording");
  p.AddOption("config", "C", "the daemon's configuration file (default: built-in defaults)");
  p.AddOption("output", "EST.tum", "online estimate, one pose per odometry message (required)");
  p.AddOption("smoothed-output", "S.tum", "fixed-lag smoothed keyframe poses");
  p.AddOption("map-output", "APS.csv", "final AP map (CSV, or JSON for *.json)");
  p.AddOption("map-input", "MAP", "start from an AP map file (as saved by the daemon)");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  if (!p.Has("output")) throw UsageError("--output is required");
  const v1::DaemonConfig config = DaemonConfigOption(p);

  struct stat st {};
  const std::string rec = p.Get("R");
  ProgressBar bar(stdout, ::stat(rec.c_str(), &st) == 0 ? static_cast<uint64_t>(st.st_size) : 0,
                  "B");
  const OfflineRunResult r = RunOffline(rec, config, p.Get("map-input"), OnProgress, &bar);
  bar.Finish();
  WriteTum(p.Get("output"), r.online);
  if (p.Has("smoothed-output")) WriteTum(p.Get("smoothed-output"), r.smoothed);
  if (p.Has("map-output")) WriteApMap(p.Get("map-output"), r.map);
  uint64_t rejected = 0;
  for (const auto& [k, v] : r.rejected) rejected += v;
  std::printf(
      "%llu inputs in %.2f s: %zu poses, %zu keyframes, %llu solves, %d APs, "
      "%llu rejected\n",
      static_cast<unsigned long long>(r.inputs), r.wall_s, r.online.size(), r.smoothed.size(),
      static_cast<unsigned long long>(r.solves), r.map.aps_size(),
      static_cast<unsigned long long>(rejected));
  for (const auto& [k, v] : r.rejected) {
    std::printf("  rejected %s: %llu\n", k.c_str(), static_cast<unsigned long long>(v));
  }
  std::fputs(FormatTurnConsistency(r.turn_consistency).c_str(), stdout);
  // The estimator's and Ceres' warnings (e.g. a rank-deficient Jacobian when
  // a covariance is not observable yet), counted instead of interleaved above.
  std::fputs(ReportLibraryLogs().c_str(), stdout);
  if (!r.recording_error.empty()) {
    std::fflush(stdout);
    std::cerr << "viwid run: warning: " << r.recording_error
              << " — the outputs cover what came before it\n";
    return 1;
  }
  return 0;
}

}  // namespace viwid::tool
