// viwid_sim_stats: simulates a preset and prints its bearing-error, odometry
// and RSSI statistics beside the DESIGN §6 targets (docs/simulator.md).
//
//   viwid_sim_stats [--preset office|office-3h] [--odometry vio|wheel|perfect]
//                   [--array square|linear] [--duration S] [--seed N]
//                   [--seeds N] [--rate HZ] [--rssi-table]
// --seeds N runs seeds seed..seed+N-1 and also prints the median over runs.
// --rssi-table also prints which share of the updates the RSSI filter keeps,
// by distance and walls crossed (re-simulates without the filter).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "viwid/sim/scenario.h"
#include "viwid/sim/stats.h"

namespace {

using viwid::sim::ArrayKind;
using viwid::sim::OdometryKind;

struct Args {
  std::string preset = "office";
  OdometryKind odometry = OdometryKind::kVioLike;
  ArrayKind array = ArrayKind::kSquare;
  double duration_s = -1.0;
  uint64_t seed = 1;
  int seeds = 1;
  double rate_hz = 20.0;
  bool rssi_table = false;
};

[[noreturn]] void Usage(const char* why) {
  std::fprintf(stderr,
               "error: %s\nusage: viwid_sim_stats [--preset office|office-3h] "
               "[--odometry vio|wheel|perfect] [--array square|linear] [--duration S] "
               "[--seed N] [--seeds N] [--rate HZ] [--rssi-table]\n",
               why);
  std::exit(2);
}

Args Parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--help" || k == "-h") Usage("help requested");
    if (k == "--rssi-table") {
      a.rssi_table = true;
      continue;
    }
    if (i + 1 >= argc) Usage(("missing value for " + k).c_str());
    const std::string v = argv[++i];
    if (k == "--preset") {
      if (v != "office" && v != "office-3h") Usage("unknown preset");
      a.preset = v;
    } else if (k == "--odometry") {
      if (v == "vio")
        a.odometry = OdometryKind::kVioLike;
      else if (v == "wheel")
        a.odometry = OdometryKind::kWheelLike;
      else if (v == "perfect")
        a.odometry = OdometryKind::kPerfect;
      else
        Usage("unknown odometry kind");
    } else if (k == "--array") {
      if (v == "square")
        a.array = ArrayKind::kSquare;
      else if (v == "linear")
        a.array = ArrayKind::kLinear;
      else
        Usage("unknown array kind");
    } else if (k == "--duration") {
      a.duration_s = std::atof(v.c_str());
    } else if (k == "--seed") {
      a.seed = std::strtoull(v.c_str(), nullptr, 10);
    } else if (k == "--seeds") {
      a.seeds = std::atoi(v.c_str());
    } else if (k == "--rate") {
      a.rate_hz = std::atof(v.c_str());
    } else {
      Usage(("unknown option " + k).c_str());
    }
  }
  if (a.seeds < 1) Usage("--seeds must be >= 1");
  return a;
}

void PrintBearings(const viwid::sim::BearingErrorStats& s, ArrayKind array) {
  std::printf("bearing errors (%zu bearings)          measured   DESIGN §6\n", s.count);
  std::printf("  |error| median                     %6.1f°    7–8°\n", s.median_deg);
  std::printf("  |error| 80th pct                   %6.1f°    ~16°\n", s.p80_deg);
  std::printf("  |error| 90th pct                   %6.1f°    32–42°\n", s.p90_deg);
  std::printf("  |error| 99th pct                   %6.1f°    105–143°\n", s.p99_deg);
  std::printf("  share over 20°                     %6.1f%%    16–20%%\n", 100 * s.frac_over_20);
  std::printf("  share over 45°                     %6.1f%%    6–8.5%%\n", 100 * s.frac_over_45);
  std::printf("  lag-1 correlation (pooled)         %6.2f     0.82–0.92\n", s.lag1_correlation);
  if (s.lag1_per_ap.size() <= 8) {
    std::printf("  per-AP lag-1 / |bias| / rate:\n");
    for (size_t i = 0; i < s.lag1_per_ap.size(); ++i) {
      std::printf("    AP %zu: %5.2f  %5.1f°  %5.1f Hz\n", i + 1, s.lag1_per_ap[i],
                  std::abs(s.bias_deg_per_ap[i]), s.rate_hz_per_ap[i]);
    }
  } else {
    std::vector<double> bias;
    for (double b : s.bias_deg_per_ap) bias.push_back(std::abs(b));
    using viwid::sim::Percentile;
    std::printf(
        "  per-AP (%zu APs) lag-1 %.2f–%.2f, |bias| %.1f–%.1f° (median %.1f°), rate %.1f–%.1f Hz\n",
        s.lag1_per_ap.size(), Percentile(s.lag1_per_ap, 0), Percentile(s.lag1_per_ap, 100),
        Percentile(bias, 0), Percentile(bias, 100), Percentile(bias, 50),
        Percentile(s.rate_hz_per_ap, 0), Percentile(s.rate_hz_per_ap, 100));
  }
  std::printf("  (targets: bias 3–7°, updates 11–14 Hz)\n");
  std::printf("  in bad stretches                   %6.1f%%\n", 100 * s.bad_fraction);
  std::printf(
      "  bad stretch median / 90th / max    %5.2f / %5.2f / %5.2f s   ~0.5 s, up to 12 s (%zu)\n",
      s.bad_median_s, s.bad_p90_s, s.bad_max_s, s.bad_count);
  std::printf("  runs |error|>20° median / max      %5.2f / %5.2f s\n", s.run20_median_s,
              s.run20_max_s);
  if (array == ArrayKind::kLinear) {
    std::printf("  beyond 75°: share over 45°         %6.1f%%  (>50%%, %zu bearings)\n",
                100 * s.frac_over_45_beyond_75, s.count_beyond_75);
    std::printf(
        "  beyond 60°: share mirrored         %6.1f%%  (%zu bearings; mirror-prone APs only)\n",
        100 * s.frac_mirrored_beyond_60, s.count_beyond_60);
    std::printf("  within 60°: median / 90th / >45°   %5.1f° / %5.1f° / %4.1f%%\n",
                s.within_60_median_deg, s.within_60_p90_deg, 100 * s.within_60_frac_over_45);
  }
}

// Share of updates at or above the filter threshold by 3D distance and walls.
void PrintRssiTable(viwid::sim::ScenarioConfig c) {
  const double threshold = c.rssi.min_report_dbm;
  c.rssi.min_report_dbm = -1e9;
  const viwid::sim::SimulatedRun run = viwid::sim::Simulate(c);
  const double edges[] = {0, 4, 8, 12, 16, 1e9};
  long kept[5][3] = {}, total[5][3] = {};
  for (const auto& b : run.bearings) {
    const Eigen::Vector3d p = (run.trajectory.PoseAt(b.t_ns) * run.body_T_array).translation();
    const double d = (run.aps[static_cast<size_t>(b.ap_index)].position - p).norm();
    int bin = 0;
    while (bin < 4 && d >= edges[bin + 1]) ++bin;
    const int w = b.walls_crossed > 2 ? 2 : b.walls_crossed;
    ++total[bin][w];
    kept[bin][w] += b.rssi_dbm >= threshold;
  }
  std::printf("RSSI filter (%.0f dBm) keeps, by distance and interior walls crossed:\n", threshold);
  std::printf("  distance      0 walls         1 wall          2+ walls\n");
  const char* names[] = {"0-4 m  ", "4-8 m  ", "8-12 m ", "12-16 m", "16+ m  "};
  for (int i = 0; i < 5; ++i) {
    std::printf("  %s", names[i]);
    for (int w = 0; w < 3; ++w) {
      if (total[i][w] == 0) {
        std::printf("      -        ");
      } else {
        std::printf("  %5.1f%% (%5ld)", 100.0 * kept[i][w] / total[i][w], total[i][w]);
      }
    }
    std::printf("\n");
  }
  long k_all = 0, t_all = 0;
  for (int i = 0; i < 5; ++i) {
    for (int w = 0; w < 3; ++w) {
      k_all += kept[i][w];
      t_all += total[i][w];
    }
  }
  std::printf("  overall %.1f%% of %ld scheduled updates\n", 100.0 * k_all / std::max(1L, t_all),
              t_all);
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = Parse(argc, argv);
  std::vector<double> medians, p90s, finals, bmed, bp90, peaks, drifts;
  std::vector<viwid::sim::SimulatedBearing> pooled;  // all seeds, APs renumbered
  int pooled_aps = 0;
  ArrayKind array = args.array;
  try {
    for (int k = 0; k < args.seeds; ++k) {
      const uint64_t seed = args.seed + static_cast<uint64_t>(k);
      viwid::sim::ScenarioConfig c = args.preset == "office-3h"
                                         ? viwid::sim::LongOfficeScenario(args.odometry, seed)
                                         : viwid::sim::OfficeScenario(args.odometry, 1380.0, seed);
      if (args.duration_s > 0) c.duration_s = args.duration_s;
      c.odometry.rate_hz = args.rate_hz;
      c.SetArray(args.array);
      const auto t0 = std::chrono::steady_clock::now();
      const viwid::sim::SimulatedRun run = viwid::sim::Simulate(c);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const auto b =
          viwid::sim::ComputeBearingStats(run.bearings, static_cast<int>(run.aps.size()));
      const auto o = viwid::sim::ComputeOdometryStats(run);
      const auto r = viwid::sim::ComputeRssiPeakStats(run);
      std::printf("=== %s, %s odometry, %s array, %.0f s, seed %llu: simulated in %.0f ms\n",
                  c.name.c_str(), viwid::sim::ToString(c.odometry.kind),
                  viwid::sim::ToString(c.array.kind), c.duration_s,
                  static_cast<unsigned long long>(seed), ms);
      std::printf("path %.0f m, %zu poses, %zu bearings\n", o.path_length_m, run.truth.size(),
                  run.bearings.size());
      if (k == 0 || args.seeds == 1) PrintBearings(b, c.array.kind);
      std::printf(
          "odometry-only XY error (unaligned): median %.2f m, 90th %.2f m, max %.2f m, final %.2f "
          "m "
          "(%.2f%% of path); yaw median %.1f°, max %.1f°; drift over %.0f m segments median "
          "%.2f%%, "
          "90th %.2f%%\n",
          o.median_m, o.p90_m, o.max_m, o.final_m, 100 * o.final_m / o.path_length_m,
          o.yaw_median_deg, o.yaw_max_deg, o.segment_m, o.drift_median_pct, o.drift_p90_pct);
      std::printf("RSSI peak -> AP distance, XY (global / first peak):");
      for (size_t i = 0; i < r.global_xy_m.size(); ++i)
        std::printf("  %.2f/%.2f", r.global_xy_m[i], r.first_xy_m[i]);
      std::printf(" m   (DESIGN §6: 0.5–4.4 m)\n");
      if (args.rssi_table && k == 0) PrintRssiTable(c);
      for (viwid::sim::SimulatedBearing bb : run.bearings) {
        bb.ap_index += pooled_aps;
        pooled.push_back(std::move(bb));
      }
      pooled_aps += static_cast<int>(run.aps.size());
      peaks.insert(peaks.end(), r.global_xy_m.begin(), r.global_xy_m.end());
      medians.push_back(o.median_m);
      drifts.push_back(o.drift_median_pct);
      p90s.push_back(o.p90_m);
      finals.push_back(o.final_m);
      bmed.push_back(b.median_deg);
      bp90.push_back(b.p90_deg);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  if (args.seeds > 1) {
    using viwid::sim::Percentile;
    std::printf(
        "=== over %d seeds: odometry median-of-medians %.2f m (range %.2f–%.2f), median 90th %.2f "
        "m, "
        "median final %.2f m; bearing median %.1f° (%.1f–%.1f), 90th %.1f° (%.1f–%.1f)\n",
        args.seeds, Percentile(medians, 50), Percentile(medians, 0), Percentile(medians, 100),
        Percentile(p90s, 50), Percentile(finals, 50), Percentile(bmed, 50), Percentile(bmed, 0),
        Percentile(bmed, 100), Percentile(bp90, 50), Percentile(bp90, 0), Percentile(bp90, 100));
    std::printf("=== drift over 10 m segments, median over seeds: %.2f%%\n",
                Percentile(drifts, 50));
    std::printf("=== pooled over %d seeds:\n", args.seeds);
    PrintBearings(viwid::sim::ComputeBearingStats(pooled, pooled_aps), array);
    std::printf(
        "RSSI peak -> AP distance XY over %zu APs: 10th %.2f, median %.2f, 90th %.2f, max %.2f m\n",
        peaks.size(), Percentile(peaks, 10), Percentile(peaks, 50), Percentile(peaks, 90),
        Percentile(peaks, 100));
  }
  return 0;
}
