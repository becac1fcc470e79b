// viwid_bench_estimator_accuracy: the accuracy tables of docs/estimator.md.
// What it runs and its options: kUsage below (also printed by --help).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bench_args.h"
#include "bench_config.h"
#include "sim_runner.h"
#include "viwid/tool/logging.h"

namespace {

const char* const kUsage =
    "viwid_bench_estimator_accuracy: simulated office runs (DESIGN §6 bearing\n"
    "errors, 20+ min) through the Estimator, scoring the ONLINE estimate (the\n"
    "pose published at each odometry sample) beside odometry alone, the batch\n"
    "optimum, Huber vs Cauchy, RSSI-peak vs triangulation initialization and the\n"
    "authors' configuration. Prints a Markdown table and writes JSON.\n"
    "\n"
    "  viwid_bench_estimator_accuracy [--odometry vio|wheel|all] [--array square|linear|all]\n"
    "      [--duration S] [--seed N] [--seeds N] [--configs a,b,...] [--json FILE]\n"
    "      [--set key=value,...]   (overrides for every configuration but the authors';\n"
    "                               bench_config.cc lists the keys)\n"
    "configs: viwid (the defaults: Cauchy, triangulation, bias estimated), huber,\n"
    "  rssi (RSSI-peak initialization), batch (nothing marginalized, the offline\n"
    "  optimum), causal (nothing marginalized, scored online: what the fixed lag\n"
    "  costs), authors (the paper's configuration), nobias, nothin (no thinning)\n";

using viwid::est::bench::ApplyOverrides;
using viwid::est::bench::Config;
using viwid::est::bench::MakeConfig;
using viwid::est::testing::Percentile;
using viwid::est::testing::RunResult;
using viwid::est::testing::RunScenario;
using viwid::est::testing::TrajectoryScore;
namespace sim = viwid::sim;

struct Row {
  std::string family;  // scenario without the seed
  std::string scenario, config;
  TrajectoryScore s;
  double ap_med = 0, ap_max = 0;
  int aps = 0;
  double solve_med = 0, solve_p99 = 0, wall = 0;
  uint64_t prior_dim = 0, failures = 0;
};

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Per scenario family and configuration over the seeds: the median of the
// per-seed figures, the worst seed, and how many seeds are worse than
// odometry alone (median or p90) — the robustness bar.
void PrintSeedSummary(const std::vector<Row>& rows) {
  std::map<std::string, const Row*> odometry;  // by scenario
  for (const Row& r : rows) {
    if (r.config == "odometry") odometry[r.scenario] = &r;
  }
  std::map<std::pair<std::string, std::string>, std::vector<const Row*>> groups;
  std::vector<std::pair<std::string, std::string>> order;
  for (const Row& r : rows) {
    const auto key = std::make_pair(r.family, r.config);
    if (groups.find(key) == groups.end()) order.push_back(key);
    groups[key].push_back(&r);
  }
  std::printf(
      "\n| scenario | config | seeds | median of medians m | median of p90 m | worst median / p90 "
      "m | "
      "median aligned m | median yaw ° | seeds worse than odometry (median / p90) |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& key : order) {
    const std::vector<const Row*>& g = groups[key];
    std::vector<double> med, p90, al, yaw;
    int worse_med = 0, worse_p90 = 0;
    for (const Row* r : g) {
      med.push_back(r->s.median_xy_m);
      p90.push_back(r->s.p90_xy_m);
      al.push_back(r->s.median_xy_aligned_m);
      yaw.push_back(r->s.median_yaw_deg);
      const Row* o = odometry[r->scenario];
      if (o != nullptr && r->config != "odometry") {
        worse_med += r->s.median_xy_m > o->s.median_xy_m ? 1 : 0;
        worse_p90 += r->s.p90_xy_m > o->s.p90_xy_m ? 1 : 0;
      }
    }
    std::printf("| %s | %s | %zu | %.2f | %.2f | %.2f / %.2f | %.2f | %.2f | %d / %d |\n",
                key.first.c_str(), key.second.c_str(), g.size(), Percentile(med, 0.5),
                Percentile(p90, 0.5), Percentile(med, 1.0), Percentile(p90, 1.0),
                Percentile(al, 0.5), Percentile(yaw, 0.5), worse_med, worse_p90);
  }
}

}  // namespace

int Run(int argc, char** argv) {
  std::string odometry = "all", array = "all", json = "",
              configs_arg = "viwid,huber,rssi,batch,authors";
  double duration = 1380.0;
  std::string overrides;
  uint64_t seed = 1;
  int seeds = 1;
  for (const auto& [k, v] : viwid::est::bench::ParseArgPairs(argc, argv, kUsage)) {
    if (k == "--odometry")
      odometry = v;
    else if (k == "--array")
      array = v;
    else if (k == "--duration")
      duration = std::atof(v.c_str());
    else if (k == "--seed")
      seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--seeds")
      seeds = std::atoi(v.c_str());
    else if (k == "--configs")
      configs_arg = v;
    else if (k == "--json")
      json = v;
    else if (k == "--set")
      overrides = v;
    else
      return viwid::est::bench::UnknownOption(k);
  }
  viwid::est::bench::RequireAtLeast("--seeds", seeds, 1);
  viwid::est::bench::RequireOneOf("--odometry", odometry, {"vio", "wheel", "all"});
  viwid::est::bench::RequireOneOf("--array", array, {"square", "linear", "all"});
  std::vector<sim::OdometryKind> odos;
  if (odometry == "all" || odometry == "vio") odos.push_back(sim::OdometryKind::kVioLike);
  if (odometry == "all" || odometry == "wheel") odos.push_back(sim::OdometryKind::kWheelLike);
  std::vector<sim::ArrayKind> arrays;
  if (array == "all" || array == "square") arrays.push_back(sim::ArrayKind::kSquare);
  if (array == "all" || array == "linear") arrays.push_back(sim::ArrayKind::kLinear);
  const std::vector<std::string> configs = Split(configs_arg);

  std::vector<Row> rows;
  for (sim::OdometryKind ok : odos) {
    for (sim::ArrayKind ak : arrays) {
      for (int si = 0; si < seeds; ++si) {
        sim::ScenarioConfig sc =
            sim::OfficeScenario(ok, duration, seed + static_cast<uint64_t>(si));
        sc.SetArray(ak);
        const sim::SimulatedRun run = sim::Simulate(sc);
        const std::string family = std::string(sim::ToString(ok)) + "/" + sim::ToString(ak);
        const std::string scenario =
            family + "/seed" + std::to_string(seed + static_cast<uint64_t>(si));
        bool odo_done = false;
        for (const std::string& name : configs) {
          Config c = MakeConfig(name, run);
          if (name != "authors") ApplyOverrides(overrides, &c);
          const RunResult r = RunScenario(run, c.options, c.tuning, c.batch ? 50 : 0);
          if (!odo_done) {
            Row o;
            o.family = family;
            o.scenario = scenario;
            o.config = "odometry";
            o.s = r.odometry;
            rows.push_back(o);
            odo_done = true;
          }
          Row row;
          row.family = family;
          row.scenario = scenario;
          row.config = name;
          row.s = c.batch ? r.keyframes : r.online;
          row.aps = r.aps_initialized;
          row.ap_med = Percentile(r.ap_errors_m, 0.5);
          row.ap_max = Percentile(r.ap_errors_m, 1.0);
          row.solve_med = Percentile(r.solve_ms, 0.5);
          row.solve_p99 = Percentile(r.solve_ms, 0.99);
          row.wall = r.wall_s;
          row.prior_dim = r.max_prior_dim;
          row.failures = r.stats.solve_failures;
          rows.push_back(row);
          std::fprintf(stderr, "%s %s: online median %.2f m p90 %.2f m (%.1f s)\n",
                       scenario.c_str(), name.c_str(), row.s.median_xy_m, row.s.p90_xy_m, r.wall_s);
        }
      }
    }
  }
  std::printf(
      "| scenario | config | XY median m | XY p90 m | XY max m | SE(2)-aligned median m | aligned "
      "p90 m | "
      "yaw median ° | APs | AP err median / max m | solve median / p99 ms | failures |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    std::printf(
        "| %s | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %d | %.2f / %.2f | %.2f / %.2f | "
        "%llu |\n",
        r.scenario.c_str(), r.config.c_str(), r.s.median_xy_m, r.s.p90_xy_m, r.s.max_xy_m,
        r.s.median_xy_aligned_m, r.s.p90_xy_aligned_m, r.s.median_yaw_deg, r.aps, r.ap_med,
        r.ap_max, r.solve_med, r.solve_p99, static_cast<unsigned long long>(r.failures));
  }
  PrintSeedSummary(rows);
  if (!json.empty()) {
    std::ofstream f(json);
    f << "[\n";
    for (size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      f << "  {\"scenario\": \"" << r.scenario << "\", \"config\": \"" << r.config
        << "\", \"xy_median_m\": " << r.s.median_xy_m << ", \"xy_p90_m\": " << r.s.p90_xy_m
        << ", \"xy_max_m\": " << r.s.max_xy_m
        << ", \"xy_aligned_median_m\": " << r.s.median_xy_aligned_m
        << ", \"xy_aligned_p90_m\": " << r.s.p90_xy_aligned_m
        << ", \"yaw_median_deg\": " << r.s.median_yaw_deg << ", \"aps\": " << r.aps
        << ", \"ap_err_median_m\": " << r.ap_med << ", \"ap_err_max_m\": " << r.ap_max
        << ", \"solve_median_ms\": " << r.solve_med << ", \"solve_p99_ms\": " << r.solve_p99
        << ", \"solve_failures\": " << r.failures << ", \"max_prior_dim\": " << r.prior_dim
        << ", \"wall_s\": " << r.wall << "}" << (i + 1 < rows.size() ? "," : "") << "\n";
    }
    f << "]\n";
  }
  return 0;
}

int main(int argc, char** argv) {
  viwid::tool::InitToolLogging(argv[0]);  // Ceres' warnings counted, not interleaved
  return viwid::est::bench::RunReportingErrors([&] { return Run(argc, argv); });
}
