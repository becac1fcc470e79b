// viwid_bench_estimator_linear_oracle: the linear array's loss, the estimator's
// part and the array's. What it does and its options: kUsage below (--help).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_args.h"
#include "bench_config.h"
#include "sim_runner.h"
#include "viwid/tool/logging.h"

namespace {

const char* const kUsage =
    "viwid_bench_estimator_linear_oracle: how much of the linear array's loss\n"
    "against the square array is the estimator's, and how much the array's.\n"
    "It edits the simulated bearings WITH THE TRUTH before the estimator sees\n"
    "them (a diagnosis only: no robot knows the truth) and scores the online\n"
    "estimate like viwid_bench_estimator_accuracy (defaults unless --set).\n"
    "\n"
    "  viwid_bench_estimator_linear_oracle [--array square|linear] [--cone DEG]\n"
    "      [--unfold 0|1] [--duration S] [--seed N] [--seeds N] [--set key=value,...]\n"
    "\n"
    "--cone DEG drops every bearing whose true direction is more than DEG from\n"
    "  the array's broadside (folded to the front half; 90 keeps all). With\n"
    "  --array square it restricts the square array's own bearings to the\n"
    "  directions a linear array sees well.\n"
    "--unfold 1 (linear) replaces each report by its true branch (the mirror\n"
    "  undone, a bearing from behind turned back) and marks it unambiguous.\n"
    "docs/estimator.md (\"Linear arrays\") has the measured table.\n";

namespace sim = viwid::sim;
namespace est = viwid::est;

// The report's true branch, unambiguous.
void Unfold(const sim::SimulatedRun& run, sim::SimulatedBearing* b) {
  double z = b->azimuth_rad;
  if (b->mirrored) z = sim::WrapAngle(M_PI - z);
  const double folded = sim::FoldFront(b->true_azimuth_rad);
  const bool behind = std::abs(sim::WrapAngle(b->true_azimuth_rad - folded)) > 1e-6;
  // A bearing from behind was reported folded to the front, bias included:
  // z = π − θ + bias, so θ + bias = π − z + 2·bias.
  if (behind) z = sim::WrapAngle(M_PI - z + 2.0 * run.aps[b->ap_index].bias_rad);
  b->azimuth_rad = z;
  b->front_back_ambiguous = false;
}

}  // namespace

int Run(int argc, char** argv) {
  std::string array = "linear", overrides;
  double cone_deg = 90.0, duration = 1380.0;
  bool unfold = false;
  uint64_t seed = 1;
  int seeds = 1;
  for (const auto& [k, v] : est::bench::ParseArgPairs(argc, argv, kUsage)) {
    if (k == "--array")
      array = v;
    else if (k == "--cone")
      cone_deg = std::atof(v.c_str());
    else if (k == "--unfold")
      unfold = std::atoi(v.c_str()) != 0;
    else if (k == "--duration")
      duration = std::atof(v.c_str());
    else if (k == "--seed")
      seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--seeds")
      seeds = std::atoi(v.c_str());
    else if (k == "--set")
      overrides = v;
    else
      return est::bench::UnknownOption(k);
  }
  est::bench::RequireAtLeast("--seeds", seeds, 1);
  est::bench::RequireOneOf("--array", array, {"square", "linear"});
  const bool linear = array == "linear";
  const double cone = cone_deg * M_PI / 180.0;
  std::vector<double> medians, p90s;
  for (int si = 0; si < seeds; ++si) {
    const uint64_t s = seed + static_cast<uint64_t>(si);
    sim::ScenarioConfig sc = sim::OfficeScenario(sim::OdometryKind::kVioLike, duration, s);
    if (linear) sc.SetArray(sim::ArrayKind::kLinear);
    sim::SimulatedRun run = sim::Simulate(sc);
    std::vector<sim::SimulatedBearing> kept;
    for (sim::SimulatedBearing b : run.bearings) {
      if (std::abs(sim::FoldFront(b.true_azimuth_rad)) > cone) continue;
      if (linear && unfold) Unfold(run, &b);
      kept.push_back(b);
    }
    const size_t dropped = run.bearings.size() - kept.size();
    run.bearings = std::move(kept);
    est::bench::Config c = est::bench::MakeConfig("viwid", run);
    est::bench::ApplyOverrides(overrides, &c);
    const est::testing::RunResult r = est::testing::RunScenario(run, c.options, c.tuning, 0);
    std::printf(
        "seed %llu: online median %.3f m p90 %.3f m (odometry %.3f m), %zu bearings dropped\n",
        static_cast<unsigned long long>(s), r.online.median_xy_m, r.online.p90_xy_m,
        r.odometry.median_xy_m, dropped);
    medians.push_back(r.online.median_xy_m);
    p90s.push_back(r.online.p90_xy_m);
  }
  std::printf("%s cone %.0f° unfold %d, %d seeds: median of medians %.3f m, of p90s %.3f m\n",
              array.c_str(), cone_deg, unfold ? 1 : 0, seeds,
              est::testing::Percentile(medians, 0.5), est::testing::Percentile(p90s, 0.5));
  return 0;
}

int main(int argc, char** argv) {
  viwid::tool::InitToolLogging(argv[0]);  // Ceres' warnings counted, not interleaved
  return est::bench::RunReportingErrors([&] { return Run(argc, argv); });
}
