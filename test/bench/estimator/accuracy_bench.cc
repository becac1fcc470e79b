// viwid_bench_estimator_accuracy: simulated office runs (DESIGN §6 bearing
// errors, 20+ min) through the Estimator, scoring the ONLINE estimate (the
// pose published at each odometry sample) beside odometry alone, the batch
// optimum, Huber vs Cauchy, RSSI-peak vs triangulation initialization and the
// authors' configuration. Prints a Markdown table and writes JSON.
//
//   viwid_bench_estimator_accuracy [--odometry vio|wheel|all] [--array square|linear|all]
//       [--duration S] [--seed N] [--seeds N] [--configs a,b,...] [--json FILE]
//       [--sigma RAD]   (bearing σ of every configuration but the authors')
// configs: viwid (the defaults: Cauchy, triangulation, bias estimated), huber,
//   rssi (RSSI-peak initialization), batch (nothing marginalized, the offline
//   optimum), authors (the paper's configuration), nobias, nothin (no thinning)
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sim_runner.h"

namespace {

using viwid::est::EstimatorOptions;
using viwid::est::EstimatorTuning;
using viwid::est::testing::Percentile;
using viwid::est::testing::RunResult;
using viwid::est::testing::RunScenario;
using viwid::est::testing::TrajectoryScore;
namespace sim = viwid::sim;

struct Config {
  std::string name;
  EstimatorOptions options;
  EstimatorTuning tuning;
  bool batch = false;
};

Config MakeConfig(const std::string& name, const sim::SimulatedRun& run, double sigma) {
  Config c;
  c.name = name;
  c.options = viwid::est::testing::OptionsFor(run);
  if (sigma > 0.0) c.options.bearing_sigma_rad = sigma;
  if (name == "huber") {
    c.options.loss = viwid::est::RobustLoss::kHuber;
    c.options.loss_scale = 1.345;
  } else if (name == "rssi") {
    c.options.ap_init = viwid::est::ApInitMethod::kRssiPeak;
  } else if (name == "batch") {
    c.options.batch = true;
    c.batch = true;
  } else if (name == "nobias") {
    c.options.ap_bias_sigma_rad = 0.0;
  } else if (name == "nothin") {
    c.options.thin_bearings_per_keyframe = false;
  } else if (name == "authors") {
    // The paper's GTSAM configuration as re-run in DESIGN §6: σ 32°, Huber
    // 1.345, RSSI-peak initialization with a 1 m AP prior, every bearing,
    // no gate, no maturity, 60 s fixed lag.
    c.options.bearing_sigma_rad = 32.0 * M_PI / 180.0;
    c.options.loss = viwid::est::RobustLoss::kHuber;
    c.options.loss_scale = 1.345;
    c.options.ap_init = viwid::est::ApInitMethod::kRssiPeak;
    c.options.window_s = 60.0;
    c.options.gate_rad = M_PI;
    c.options.thin_bearings_per_keyframe = false;
    c.options.ap_bias_sigma_rad = 0.0;
    c.tuning.ap_xy_prior_sigma_m = 1.0;
    c.tuning.maturity_sigma_m = 0.0;
    c.tuning.prior_inlier_sigmas = 1e9;
  }
  return c;
}

struct Row {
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

}  // namespace

int main(int argc, char** argv) {
  std::string odometry = "all", array = "all", json = "", configs_arg = "viwid,huber,rssi,batch,authors";
  double duration = 1380.0;
  double sigma = 0.0;
  uint64_t seed = 1;
  int seeds = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--odometry") odometry = v;
    else if (k == "--array") array = v;
    else if (k == "--duration") duration = std::atof(v.c_str());
    else if (k == "--seed") seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--seeds") seeds = std::atoi(v.c_str());
    else if (k == "--configs") configs_arg = v;
    else if (k == "--json") json = v;
    else if (k == "--sigma") sigma = std::atof(v.c_str());
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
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
        sim::ScenarioConfig sc = sim::OfficeScenario(ok, duration, seed + static_cast<uint64_t>(si));
        sc.SetArray(ak);
        const sim::SimulatedRun run = sim::Simulate(sc);
        const std::string scenario = std::string(sim::ToString(ok)) + "/" + sim::ToString(ak) +
                                     "/seed" + std::to_string(seed + static_cast<uint64_t>(si));
        bool odo_done = false;
        for (const std::string& name : configs) {
          const Config c = MakeConfig(name, run, sigma);
          const RunResult r = RunScenario(run, c.options, c.tuning, c.batch ? 50 : 0);
          if (!odo_done) {
            Row o;
            o.scenario = scenario;
            o.config = "odometry";
            o.s = r.odometry;
            rows.push_back(o);
            odo_done = true;
          }
          Row row;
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
          std::fprintf(stderr, "%s %s: online median %.2f m p90 %.2f m (%.1f s)\n", scenario.c_str(),
                       name.c_str(), row.s.median_xy_m, row.s.p90_xy_m, r.wall_s);
        }
      }
    }
  }
  std::printf(
      "| scenario | config | XY median m | XY p90 m | XY max m | SE(2)-aligned median m | aligned p90 m | "
      "yaw median ° | APs | AP err median / max m | solve median / p99 ms | failures |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    std::printf("| %s | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %d | %.2f / %.2f | %.2f / %.2f | %llu |\n",
                r.scenario.c_str(), r.config.c_str(), r.s.median_xy_m, r.s.p90_xy_m, r.s.max_xy_m,
                r.s.median_xy_aligned_m, r.s.p90_xy_aligned_m, r.s.median_yaw_deg, r.aps, r.ap_med,
                r.ap_max, r.solve_med, r.solve_p99, static_cast<unsigned long long>(r.failures));
  }
  if (!json.empty()) {
    std::ofstream f(json);
    f << "[\n";
    for (size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      f << "  {\"scenario\": \"" << r.scenario << "\", \"config\": \"" << r.config
        << "\", \"xy_median_m\": " << r.s.median_xy_m << ", \"xy_p90_m\": " << r.s.p90_xy_m
        << ", \"xy_max_m\": " << r.s.max_xy_m << ", \"xy_aligned_median_m\": " << r.s.median_xy_aligned_m
        << ", \"xy_aligned_p90_m\": " << r.s.p90_xy_aligned_m << ", \"yaw_median_deg\": " << r.s.median_yaw_deg
        << ", \"aps\": " << r.aps << ", \"ap_err_median_m\": " << r.ap_med << ", \"ap_err_max_m\": " << r.ap_max
        << ", \"solve_median_ms\": " << r.solve_med << ", \"solve_p99_ms\": " << r.solve_p99
        << ", \"solve_failures\": " << r.failures << ", \"max_prior_dim\": " << r.prior_dim
        << ", \"wall_s\": " << r.wall << "}" << (i + 1 < rows.size() ? "," : "") << "\n";
    }
    f << "]\n";
  }
  return 0;
}
