// viwid simulate --output R [--scenario office] [--csi] [--seed N] [--odometry vio|wheel] ...
#include <iostream>

#include "viwid/io/recording.h"
#include "viwid/io/version.h"
#include "viwid/sim/stats.h"
#include "viwid/tool/ap_map_io.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/simulate.h"
#include "viwid/tool/text.h"
#include "viwid/tool/tum.h"

namespace viwid::tool {
namespace {

// "run.viwidrec" -> "run"; used to name the side files.
std::string StemOf(const std::string& path) {
  const std::string ext = ".viwidrec";
  if (path.size() > ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0) {
    return path.substr(0, path.size() - ext.size());
  }
  return path;
}

bool ParsePair(const std::string& s, char sep, double* a, double* b) {
  const size_t k = s.find(sep);
  return k != std::string::npos && ParseFiniteDouble(s.substr(0, k), a) &&
         ParseFiniteDouble(s.substr(k + 1), b);
}

sim::ScenarioConfig BaseScenario(const std::string& name, sim::OdometryKind kind, uint64_t seed) {
  if (name == "office") return sim::OfficeScenario(kind, 1380.0, seed);
  if (name == "office-3h") return sim::LongOfficeScenario(kind, seed);
  if (name == "loop") {
    sim::ScenarioConfig c = sim::OfficeScenario(kind, 600.0, seed);
    c.name = "loop";
    c.path.kind = sim::PathKind::kRectangleLoop;
    return c;
  }
  throw UsageError("--scenario must be office, office-3h or loop");
}

Trajectory TruthTrajectory(const sim::SimulatedRun& run) {
  Trajectory t;
  t.reserve(run.truth.size());
  for (const sim::TruthPose& p : run.truth) t.push_back({p.t_ns, p.world_T_body});
  return t;
}

Trajectory OdometryTrajectory(const sim::SimulatedRun& run) {
  Trajectory t;
  t.reserve(run.odometry.size());
  for (const sim::OdometrySample& o : run.odometry) t.push_back({o.t_ns, o.odom_T_body});
  return t;
}

}  // namespace

int CmdSimulate(int argc, char** argv) {
  ArgParser p("simulate", "--output R [--scenario office] [--csi] [--seed N] [options]",
              "Simulates a robot driving through a building with WiFi APs and writes:\n"
              "  R                     the recording (odometry + bearings, or + raw CSI)\n"
              "  <R>.groundtruth.tum   true body poses (TUM)\n"
              "  <R>.odometry.tum      the drifting odometry alone (the baseline)\n"
              "  <R>.aps.csv           true AP positions (ap_id,x,y,z)\n"
              "(<R> is R without .viwidrec). All share the building frame, in which the\n"
              "odometry starts at the true pose. Built-in scenarios: office (the paper's data\n"
              "set: 20 x 25 m, 4 APs at 2.6-2.9 m, ~400 m in 23 min, loops and revisits),\n"
              "office-3h, loop (laps of the outer corridor). Bearing errors follow\n"
              "DESIGN §6 (median ~7-8 deg, 90th ~35 deg, correlated bad stretches, NLOS).\n"
              "Deterministic for a seed.");
  p.AddOption("output", "R", "the recording to write (required)");
  p.AddOption("scenario", "NAME", "office, office-3h or loop", "office");
  p.AddOption("seed", "N", "random seed", "1");
  p.AddOption("duration", "S", "length of the run in seconds (default: the scenario's)");
  p.AddOption("odometry", "KIND", "vio, wheel or perfect", "vio");
  p.AddOption("odometry-rate", "HZ", "odometry (and ground truth) rate");
  p.AddOption("drift", "X", "multiply the odometry drift by X", "1");
  p.AddFlag("csi", "raw CSI packets (through the channel simulator) instead of bearings");
  p.AddOption("csi-rate", "HZ", "--csi: packets per AP per second", "20");
  p.AddOption("csi-bandwidth", "MHZ", "--csi: 20, 40 or 80", "20");
  p.AddOption("array", "KIND", "square (4 antennas, 19 mm) or linear", "square");
  p.AddOption("floor", "WxD", "floor size in metres, e.g. 20x25 (APs are then placed on a grid)");
  p.AddOption("aps", "N", "number of APs (placed on a grid)");
  p.AddOption("ap-height", "MIN:MAX", "AP heights for grid-placed APs, metres", "2.5:3.0");
  p.AddOption("bearing-median-deg", "D", "requested median |bearing error| (with -p90-deg)");
  p.AddOption("bearing-p90-deg", "D", "requested 90th percentile |bearing error|");
  p.AddFlag("no-nlos", "no random NLOS stretches");
  p.AddOption("groundtruth", "GT.tum", "where to write the ground truth");
  p.AddOption("odometry-output", "O.tum", "where to write the odometry");
  p.AddOption("aps-output", "APS.csv", "where to write the true APs");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  if (!p.Has("output")) throw UsageError("--output is required");
  const std::string kind_name = p.Get("odometry");
  sim::OdometryKind kind;
  if (kind_name == "vio")
    kind = sim::OdometryKind::kVioLike;
  else if (kind_name == "wheel")
    kind = sim::OdometryKind::kWheelLike;
  else if (kind_name == "perfect")
    kind = sim::OdometryKind::kPerfect;
  else
    throw UsageError("--odometry must be vio, wheel or perfect");
  const int64_t seed = p.GetInt("seed");
  if (seed < 0) throw UsageError("--seed must be non-negative");
  sim::ScenarioConfig cfg = BaseScenario(p.Get("scenario"), kind, static_cast<uint64_t>(seed));
  if (p.Has("duration")) cfg.duration_s = p.GetDouble("duration");
  if (p.Has("odometry-rate")) cfg.odometry.rate_hz = p.GetDouble("odometry-rate");
  const double drift = p.GetDouble("drift");
  if (drift < 0) throw UsageError("--drift must be >= 0");
  ScaleOdometryDrift(&cfg.odometry, drift);
  const std::string array = p.Get("array");
  if (array == "linear")
    cfg.SetArray(sim::ArrayKind::kLinear);
  else if (array != "square")
    throw UsageError("--array must be square or linear");
  if (p.Has("floor")) {
    if (!ParsePair(p.Get("floor"), 'x', &cfg.floor.width_m, &cfg.floor.depth_m)) {
      throw UsageError("--floor must look like 20x25");
    }
    cfg.aps.clear();
  }
  if (p.Has("aps")) {
    cfg.num_aps = p.GetInt("aps", 1, 256);
    cfg.aps.clear();
  }
  if (!ParsePair(p.Get("ap-height"), ':', &cfg.ap_height_min_m, &cfg.ap_height_max_m) ||
      cfg.ap_height_min_m > cfg.ap_height_max_m) {
    throw UsageError("--ap-height must look like 2.5:3.0");
  }
  if (p.GetFlag("no-nlos")) cfg.nlos.rate_per_min = 0.0;
  if (p.Has("bearing-median-deg") != p.Has("bearing-p90-deg")) {
    throw UsageError("--bearing-median-deg and --bearing-p90-deg go together");
  }
  if (p.Has("bearing-median-deg")) {
    const BearingCalibration c = CalibrateBearingErrors(
        &cfg, {p.GetDouble("bearing-median-deg"), p.GetDouble("bearing-p90-deg")});
    std::cout << "bearing error model scaled by " << c.core_scale << " (core) and " << c.bad_scale
              << " (bad stretches) in " << c.iterations << " runs\n";
  }
  const bool csi = p.GetFlag("csi");
  sim::CsiStreamOptions csi_options;
  if (csi) {
    csi_options.packet_rate_hz = p.GetDouble("csi-rate");
    if (!(csi_options.packet_rate_hz > 0) || csi_options.packet_rate_hz > 1000) {
      throw UsageError("--csi-rate must be in (0, 1000]");
    }
    const int64_t mhz = p.GetInt("csi-bandwidth");
    if (mhz != 20 && mhz != 40 && mhz != 80)
      throw UsageError("--csi-bandwidth must be 20, 40 or 80");
    csi_options.bandwidth = mhz == 20   ? csi::Bandwidth::k20MHz
                            : mhz == 40 ? csi::Bandwidth::k40MHz
                                        : csi::Bandwidth::k80MHz;
    csi_options.channel = ChannelForBandwidth(static_cast<int>(mhz));
  }

  const sim::SimulatedRun run = sim::Simulate(cfg);

  const std::string output = p.Get("output"), stem = StemOf(output);
  v1::RecordingHeader header;
  header.set_producer(std::string("viwid simulate ") + io::Version());
  if (!run.truth.empty()) header.set_start_time_ns(run.truth.front().t_ns);
  header.set_description("simulated scenario '" + cfg.name + "'");
  auto& md = *header.mutable_metadata();
  md["scenario"] = cfg.name;
  md["seed"] = std::to_string(cfg.seed);
  md["duration_s"] = std::to_string(cfg.duration_s);
  md["odometry"] = sim::ToString(cfg.odometry.kind);
  md["odometry_rate_hz"] = std::to_string(cfg.odometry.rate_hz);
  md["array"] = sim::ToString(cfg.array.kind);
  md["mode"] = csi ? "csi" : "bearings";
  if (csi) {
    md["csi_rate_hz"] = std::to_string(csi_options.packet_rate_hz);
    md["csi_channel"] = std::to_string(csi_options.channel);
  }
  const RecordingCounts counts =
      WriteSimulatedRecording(run, csi ? &csi_options : nullptr, output, header);

  const std::string gt = p.Has("groundtruth") ? p.Get("groundtruth") : stem + ".groundtruth.tum";
  const std::string odo =
      p.Has("odometry-output") ? p.Get("odometry-output") : stem + ".odometry.tum";
  const std::string aps = p.Has("aps-output") ? p.Get("aps-output") : stem + ".aps.csv";
  WriteTum(gt, TruthTrajectory(run));
  WriteTum(odo, OdometryTrajectory(run));
  std::vector<ApPosition> ap_list;
  for (const sim::SimulatedAp& a : run.aps) ap_list.push_back({a.id, a.position});
  WriteFileText(aps, FormatApCsv(ap_list));

  const sim::BearingErrorStats bs =
      sim::ComputeBearingStats(run.bearings, static_cast<int>(run.aps.size()));
  const sim::TrajectoryErrorStats os = sim::ComputeOdometryStats(run);
  if (csi) {
    std::printf(
        "wrote %s: %llu odometry, %llu CSI packets (%.1f MB) over %.0f s, %.0f m path, "
        "%zu APs\n",
        output.c_str(), static_cast<unsigned long long>(counts.odometry),
        static_cast<unsigned long long>(counts.csi), counts.bytes / 1e6, cfg.duration_s,
        os.path_length_m, run.aps.size());
  } else {
    std::printf("wrote %s: %llu odometry, %llu bearings over %.0f s, %.0f m path, %zu APs\n",
                output.c_str(), static_cast<unsigned long long>(counts.odometry),
                static_cast<unsigned long long>(counts.bearings), cfg.duration_s, os.path_length_m,
                run.aps.size());
  }
  std::printf(
      "%sbearing |error|: median %.1f deg, p90 %.1f deg; odometry XY error: median %.2f m, "
      "p90 %.2f m\n",
      csi ? "injected " : "", bs.median_deg, bs.p90_deg, os.median_m, os.p90_m);
  std::printf("ground truth %s, odometry %s, APs %s\n", gt.c_str(), odo.c_str(), aps.c_str());
  return 0;
}

}  // namespace viwid::tool
