// viwid_bench_validation: the estimator's accuracy on both sources side by
// side — runs in the independent validation format (../shared/validation/
// README.md) and runs of the project's simulator — each through the same
// path as `viwid run` (a recording through the daemon's Pipeline with a
// daemon configuration), scored online without alignment beside odometry
// alone, with the pose's tilt, height and yaw, the SE(2)-aligned error, the
// AP map and the gated bearings. Also: a one-knob-at-a-time sweep (--sweep)
// and an injected biased stretch (--inject) compared with the clean run.
#include <google/protobuf/text_format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "bench_args.h"
#include "validation_runs.h"
#include "validation_score.h"
#include "viwid/io/config.h"
#include "viwid/io/map_file.h"
#include "viwid/tool/ap_map_io.h"
#include "viwid/tool/convert.h"
#include "viwid/tool/logging.h"
#include "viwid/tool/offline_run.h"

namespace fs = std::filesystem;
using viwid::est::bench::BenchRun;
using viwid::est::bench::ConsistencyScore;
using viwid::est::bench::MapScore;
using viwid::est::bench::PublishedPose;
using viwid::est::bench::RunScore;

namespace {

constexpr const char* kUsage =
    "viwid_bench_validation: online accuracy on validation-format directories and on the\n"
    "project simulator, one table, beside odometry alone.\n"
    "  viwid_bench_validation [--validation ROOT] [--dir RUN]... [--sim-seeds N]\n"
    "      [--sim-odometry vio|wheel|both] [--sim-duration S] [--ambiguous auto|yes|no]\n"
    "      [--config FILE] [--set TEXT] [--sweep 1] [--inject AP:START_S:LEN_S:OFFSET_DEG]\n"
    "      [--variant NAME=TEXT]... [--jobs N] [--csv FILE] [--dump DIR]\n"
    "      [--surveyed-map SIGMA_M] [--odometry-truth-until S] [--starts S,S,...]\n"
    "  --validation ROOT  every subdirectory of ROOT with a groundtruth.tum\n"
    "  --set TEXT         DaemonConfig text merged last, e.g. 'estimator { window_s: 60 }'\n"
    "  --variant N=TEXT   a configuration to compare (DaemonConfig text on top); default:\n"
    "                     one, 'viwid' (the defaults)\n"
    "  --dump DIR         the online estimate of every run as DIR/<run>_<variant>.tum, beside\n"
    "                     DIR/<run>_groundtruth.tum and DIR/<run>_odometry.tum\n"
    "  --sweep 1          each main knob x0.5, x0.75, x1.25, x1.5 (and the other loss)\n"
    "  --inject ...       the AP's bearings in [START, START+LEN) s offset by OFFSET degrees\n"
    "                     with high RSSI; clean and injected runs compared after the stretch\n"
    "  --surveyed-map S   every run starts from its true AP map (a surveyed map, sigma S m\n"
    "                     per axis) loaded as `viwid run --map-input` loads a map file\n"
    "  --starts S,S,...   every run once per start time (s from its first odometry; 0 = whole\n"
    "                     run), the odometry re-zeroed to the truth there: more samples of a\n"
    "                     run's first minutes; a summary per source and config follows\n"
    "  --odometry-truth-until S  diagnostic: the odometry is the truth for its first S s and\n"
    "                     drifts as recorded after (baseline too): what the map inherits\n"
    "                     from the odometry's error before its first AP is taken away\n";

struct Variant {
  std::string name;
  std::string text;  // DaemonConfig text merged on top of the base
};

// base (the run's own), then the user's layers, then the variant: each a
// separate text, so a later one overrides an earlier one's field.
viwid::v1::DaemonConfig MakeConfig(const BenchRun& run, const std::vector<std::string>& layers) {
  viwid::v1::DaemonConfig c = run.base_config;
  google::protobuf::TextFormat::Parser parser;
  for (const std::string& t : layers) {
    if (!parser.MergeFromString(t, &c)) throw std::runtime_error("bad config text: " + t);
  }
  viwid::io::FillDefaults(&c);
  std::string error;
  if (!viwid::io::CheckDaemonConfig(c, &error)) throw std::runtime_error(error);
  return c;
}

struct Result {
  RunScore score;
  ConsistencyScore consistency;
  MapScore map;
  uint64_t gated = 0;
  std::string per_ap;  // "id=gated" per AP of the final map
  double wall_s = 0;
};

std::string g_dump_dir;  // --dump
double g_surveyed_sigma_m = 0.0;  // --surveyed-map (0: none)

// The run's true APs as a map file (what `viwid map save` writes), each with
// an isotropic σ: a surveyed map for `viwid run --map-input`.
void WriteSurveyedMap(const BenchRun& run, double sigma_m, const std::string& path) {
  viwid::v1::MapFile file;  // EncodeMapFile sets the format version
  file.mutable_map()->set_frame_id("map");
  for (const viwid::tool::ApPosition& a : run.aps) {
    viwid::v1::ApEstimate* e = file.mutable_map()->add_aps();
    e->set_ap_mac(a.id);
    e->mutable_position()->set_x(a.position.x());
    e->mutable_position()->set_y(a.position.y());
    e->mutable_position()->set_z(a.position.z());
    for (int i = 0; i < 9; ++i) e->add_covariance(i % 4 == 0 ? sigma_m * sigma_m : 0.0);
    e->set_observation_count(1000);
    e->set_state(viwid::v1::AP_STATE_DORMANT);
  }
  std::string error;
  if (!viwid::io::WriteMapFile(path, file, &error)) throw std::runtime_error(error);
}

Result RunOne(const BenchRun& run, const viwid::v1::DaemonConfig& config,
              const std::string& scratch, const std::string& variant) {
  const std::string rec = scratch + "/" + run.name + "_" + std::to_string(::getpid()) + "_" +
                          std::to_string(std::hash<std::thread::id>{}(std::this_thread::get_id())) +
                          ".viwidrec";
  viwid::est::bench::WriteRecording(run, rec);
  std::string map_file;
  if (g_surveyed_sigma_m > 0.0) {
    map_file = rec + ".map";
    WriteSurveyedMap(run, g_surveyed_sigma_m, map_file);
  }
  std::vector<PublishedPose> published;
  size_t without_covariance = 0;
  auto keep = [&](const viwid::v1::PoseEstimate& p) {
    if (p.covariance_size() != 36) {
      ++without_covariance;
      return;
    }
    PublishedPose q;
    q.t_ns = p.timestamp_ns();
    q.pose = viwid::tool::FromProto(p.pose());
    for (int i = 0; i < 36; ++i) q.covariance(i / 6, i % 6) = p.covariance(i);
    published.push_back(q);
  };
  const viwid::tool::OfflineRunResult r =
      viwid::tool::RunOffline(rec, config, map_file, nullptr, nullptr, keep);
  fs::remove(rec);
  if (!map_file.empty()) fs::remove(map_file);
  if (!g_dump_dir.empty()) {
    viwid::tool::WriteTum(g_dump_dir + "/" + run.name + "_" + variant + ".tum", r.online);
  }
  Result out;
  out.score = viwid::est::bench::ScoreTrajectory(run.groundtruth, r.online);
  out.consistency =
      viwid::est::bench::ScoreConsistency(run.groundtruth, published, without_covariance);
  std::map<std::string, Eigen::Matrix3d> ap_covariances;
  for (const viwid::v1::ApEstimate& a : r.map.aps()) {
    if (a.covariance_size() != 9) continue;
    Eigen::Matrix3d& c = ap_covariances[a.ap_mac()];
    for (int i = 0; i < 9; ++i) c(i / 3, i % 3) = a.covariance(i);
  }
  out.map = viwid::est::bench::ScoreMap(run.aps, viwid::tool::ApPositions(r.map), ap_covariances);
  out.gated = r.bearings_gated;
  for (const viwid::v1::ApEstimate& a : r.map.aps()) {
    out.per_ap += (out.per_ap.empty() ? "" : " ") + a.ap_mac() + "=" +
                  std::to_string(a.bearings_gated());
  }
  out.wall_s = r.wall_s;
  return out;
}

// Runs every (run, variant) pair on `jobs` threads; results[run][variant].
std::vector<std::vector<Result>> RunAll(const std::vector<BenchRun>& runs,
                                        const std::vector<Variant>& variants,
                                        const std::vector<std::string>& layers, int jobs,
                                        const std::string& scratch) {
  std::vector<std::vector<Result>> results(runs.size(), std::vector<Result>(variants.size()));
  std::vector<std::pair<size_t, size_t>> todo;
  for (size_t r = 0; r < runs.size(); ++r)
    for (size_t v = 0; v < variants.size(); ++v) todo.emplace_back(r, v);
  std::mutex mu;
  size_t next = 0;
  std::string first_error;
  auto worker = [&]() {
    for (;;) {
      size_t i;
      {
        std::lock_guard<std::mutex> lock(mu);
        if (next >= todo.size() || !first_error.empty()) return;
        i = next++;
      }
      const auto [r, v] = todo[i];
      try {
        std::vector<std::string> l = layers;
        l.push_back(variants[v].text);
        results[r][v] = RunOne(runs[r], MakeConfig(runs[r], l), scratch, variants[v].name);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mu);
        first_error = runs[r].name + " / " + variants[v].name + ": " + e.what();
      }
      std::fprintf(stderr, ".");
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  std::fprintf(stderr, "\n");
  if (!first_error.empty()) throw std::runtime_error(first_error);
  return results;
}

// odometry[r]: run r's odometry alone, scored once by main.
void PrintMainTable(const std::vector<BenchRun>& runs, const std::vector<RunScore>& odometry,
                    const std::vector<Variant>& variants,
                    const std::vector<std::vector<Result>>& results, std::FILE* csv) {
  std::printf(
      "\n| run | source | config | XY median / p90 / max m | SE(2) median / p90 m | yaw median ° | "
      "tilt p90 ° | abs z p90 m | APs found | AP XY median / max m | AP abs z max m | gated | "
      "gated per AP |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  if (csv) {
    std::fprintf(csv,
                 "run,source,config,xy_median,xy_p90,xy_max,se2_median,se2_p90,yaw_median_deg,"
                 "tilt_p90_deg,z_p90_m,aps_found,ap_xy_median,ap_xy_max,ap_z_max,gated,"
                 "xy_nees_median,xy_nees_within_95,yaw_nees_median\n");
  }
  for (size_t r = 0; r < runs.size(); ++r) {
    const RunScore& o = odometry[r];
    std::printf("| %s | %s | odometry | %.2f / %.2f / %.2f | %.2f / %.2f | %.2f | %.2f | %.3f | "
                "| | | | |\n",
                runs[r].name.c_str(), runs[r].source.c_str(), o.xy_median, o.xy_p90, o.xy_max,
                o.se2_median, o.se2_p90, o.yaw_median_deg, o.tilt_p90_deg, o.z_p90_m);
    for (size_t v = 0; v < variants.size(); ++v) {
      const Result& x = results[r][v];
      const RunScore& s = x.score;
      std::printf("| %s | %s | %s | %.2f / %.2f / %.2f | %.2f / %.2f | %.2f | %.2f | %.3f | %d/%zu | "
                  "%.2f / %.2f | %.2f | %llu | %s |\n",
                  runs[r].name.c_str(), runs[r].source.c_str(), variants[v].name.c_str(),
                  s.xy_median, s.xy_p90, s.xy_max, s.se2_median, s.se2_p90, s.yaw_median_deg,
                  s.tilt_p90_deg, s.z_p90_m, x.map.found, runs[r].aps.size(), x.map.xy_median,
                  x.map.xy_max, x.map.z_max, static_cast<unsigned long long>(x.gated),
                  x.per_ap.c_str());
      if (csv) {
        const ConsistencyScore& c = x.consistency;
        std::fprintf(csv,
                     "%s,%s,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.4f,%d,%.4f,%.4f,%.4f,%llu,%.3f,"
                     "%.3f,%.3f\n",
                     runs[r].name.c_str(), runs[r].source.c_str(), variants[v].name.c_str(),
                     s.xy_median, s.xy_p90, s.xy_max, s.se2_median, s.se2_p90, s.yaw_median_deg,
                     s.tilt_p90_deg, s.z_p90_m, x.map.found, x.map.xy_median, x.map.xy_max,
                     x.map.z_max, static_cast<unsigned long long>(x.gated), c.xy_nees_median,
                     c.xy_within_95, c.yaw_nees_median);
      }
    }
  }
}

// The published covariance against the error (ConsistencyScore): what a
// filter fusing the pose would be told, beside what it would meet.
void PrintConsistencyTable(const std::vector<BenchRun>& runs, const std::vector<Variant>& variants,
                           const std::vector<std::vector<Result>>& results) {
  std::printf(
      "\nPublished covariance against the error (consistent: XY NEES median 1.39 and 95%% of "
      "it <= 5.99, yaw NEES median 0.45)\n\n"
      "| run | config | XY NEES median | XY NEES <= 5.99 | yaw NEES median | XY sigma median m | "
      "XY error median m | poses with / without covariance | final map: AP XY NEES median |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  for (size_t r = 0; r < runs.size(); ++r) {
    for (size_t v = 0; v < variants.size(); ++v) {
      const Result& x = results[r][v];
      const ConsistencyScore& c = x.consistency;
      std::printf("| %s | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %zu / %zu | %.2f |\n",
                  runs[r].name.c_str(), variants[v].name.c_str(), c.xy_nees_median, c.xy_within_95,
                  c.yaw_nees_median, c.xy_sigma_median, x.score.xy_median, c.samples, c.without,
                  x.map.xy_nees_median);
    }
  }
}

// Per source and configuration, over the runs: the median of the runs' XY
// medians and p90s beside odometry's, the worst run, and how many runs are
// worse than their odometry at the median and at the maximum (issue 16's
// "no divergence": the maximum at most the odometry's). Single runs move with rounding
// (docs/estimator.md); a change is judged on many. The "median" of an even
// count is the upper of the two middle values (what the figures in
// docs/estimator.md and docs/notes were measured with).
void PrintSummary(const std::vector<BenchRun>& runs, const std::vector<RunScore>& odometry,
                  const std::vector<Variant>& variants,
                  const std::vector<std::vector<Result>>& results) {
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  std::printf(
      "\n| source | config | runs | median of XY medians / p90s m (odometry) | worst median m | "
      "medians worse than odometry | maxima above odometry's |\n|---|---|---|---|---|---|---|\n");
  for (const char* source : {"validation", "simulator"}) {
    for (size_t v = 0; v < variants.size(); ++v) {
      std::vector<double> med, p90, omed, op90;
      int worse = 0;
      int above_max = 0;
      for (size_t r = 0; r < runs.size(); ++r) {
        if (runs[r].source != source) continue;
        const RunScore& o = odometry[r];
        const RunScore& s = results[r][v].score;
        med.push_back(s.xy_median);
        p90.push_back(s.xy_p90);
        omed.push_back(o.xy_median);
        op90.push_back(o.xy_p90);
        worse += s.xy_median > o.xy_median;
        above_max += s.xy_max > o.xy_max;
      }
      if (med.empty()) continue;
      std::printf("| %s | %s | %zu | %.2f / %.2f (%.2f / %.2f) | %.2f | %d | %d |\n", source,
                  variants[v].name.c_str(), med.size(), median(med), median(p90), median(omed),
                  median(op90), *std::max_element(med.begin(), med.end()), worse, above_max);
    }
  }
}

// The sweep: the defaults and each knob alone at x0.5 .. x1.5.
std::vector<Variant> SweepVariants() {
  const viwid::v1::DaemonConfig d = viwid::io::DefaultDaemonConfig();
  const viwid::v1::EstimatorConfig& e = d.estimator();
  struct Knob {
    const char* name;
    std::function<std::string(double)> text;
  };
  auto field = [](const char* f, double v) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "estimator { %s: %.6g }", f, v);
    return std::string(buf);
  };
  const std::vector<Knob> knobs = {
      {"bearing_sigma_rad",
       [&](double k) { return field("bearing_sigma_rad", e.bearing_sigma_rad() * k); }},
      {"loss_scale", [&](double k) { return field("loss_scale", e.loss_scale() * k); }},
      {"gate_rad", [&](double k) { return field("gate_rad", e.gate_rad() * k); }},
      {"window_s", [&](double k) { return field("window_s", e.window_s() * k); }},
      {"ap_bias_sigma_rad",
       [&](double k) { return field("ap_bias_sigma_rad", e.ap_bias_sigma_rad() * k); }},
      {"keyframe_spacing",
       [&](double k) {
         return field("keyframe_interval_s", e.keyframe_interval_s() * k) + " " +
                field("keyframe_translation_m", e.keyframe_translation_m() * k) + " " +
                field("keyframe_rotation_rad", e.keyframe_rotation_rad() * k);
       }},
  };
  std::vector<Variant> v = {{"defaults", ""}};
  for (const Knob& knob : knobs) {
    for (double k : {0.5, 0.75, 1.25, 1.5}) {
      char name[96];
      std::snprintf(name, sizeof(name), "%s x%.2f", knob.name, k);
      v.push_back({name, knob.text(k)});
    }
  }
  v.push_back({e.loss() == viwid::v1::EstimatorConfig::CAUCHY ? "loss HUBER" : "loss CAUCHY",
               e.loss() == viwid::v1::EstimatorConfig::CAUCHY ? "estimator { loss: HUBER }"
                                                              : "estimator { loss: CAUCHY }"});
  return v;
}

void PrintSweepTable(const std::vector<BenchRun>& runs, const std::vector<Variant>& variants,
                     const std::vector<std::vector<Result>>& results) {
  std::printf("\nSweep: median XY error m (ratio to the defaults) per run\n\n| point |");
  for (const BenchRun& r : runs) std::printf(" %s |", r.name.c_str());
  std::printf(" worst ratio |\n|---|");
  for (size_t i = 0; i <= runs.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (size_t v = 0; v < variants.size(); ++v) {
    std::printf("| %s |", variants[v].name.c_str());
    double worst = 0;
    for (size_t r = 0; r < runs.size(); ++r) {
      const double m = results[r][v].score.xy_median, d = results[r][0].score.xy_median;
      const double ratio = d > 0 ? m / d : 0;
      worst = std::max(worst, ratio);
      std::printf(" %.2f (%.2f) |", m, ratio);
    }
    std::printf(" %.2f%s |\n", worst, worst > 1.5 ? " CLIFF" : "");
  }
}

// The injected run against the clean one: the largest excess of its error
// during the stretch and from 30 s after it on.
// `changed`: the bearings the stretch edited per run. A stretch whose AP is
// hardly heard then tests nothing, and its zero excess says nothing.
void PrintInjectTable(const std::vector<BenchRun>& runs, const std::vector<int>& changed,
                      const std::vector<Result>& clean, const std::vector<Result>& injected,
                      double end_s) {
  std::printf(
      "\nInjected stretch: XY error excess over the clean run, m\n\n"
      "| run | bearings in the stretch | clean median | injected median | max excess in stretch "
      "| max excess from end+30 s | time back within 0.3 m s after end |\n"
      "|---|---|---|---|---|---|---|\n");
  for (size_t r = 0; r < runs.size(); ++r) {
    const int64_t t0 = runs[r].odometry.front().t_ns;
    const RunScore& c = clean[r].score;
    const RunScore& j = injected[r].score;
    std::map<int64_t, double> ce;
    for (size_t i = 0; i < c.t_ns.size(); ++i) ce[c.t_ns[i]] = c.xy_err[i];
    double in_stretch = 0, after = 0, last_bad_s = -1;
    for (size_t i = 0; i < j.t_ns.size(); ++i) {
      auto it = ce.find(j.t_ns[i]);
      if (it == ce.end()) continue;
      const double t = 1e-9 * static_cast<double>(j.t_ns[i] - t0);
      const double excess = j.xy_err[i] - it->second;
      if (t < end_s) {
        in_stretch = std::max(in_stretch, excess);
      } else {
        if (t >= end_s + 30.0) after = std::max(after, excess);
        if (excess > 0.3) last_bad_s = t - end_s;
      }
    }
    std::printf("| %s | %d | %.2f | %.2f | %.2f | %.2f | %.1f |\n", runs[r].name.c_str(),
                changed[r], c.xy_median, j.xy_median, in_stretch, after, std::max(0.0, last_bad_s));
  }
}

}  // namespace

int main(int argc, char** argv) {
  viwid::tool::InitToolLogging(argv[0]);  // Ceres' warnings counted, not interleaved
  std::vector<std::string> dirs, layers;
  std::string ambiguous = "auto", sim_odometry = "vio", csv_path, inject;
  int sim_seeds = 0, jobs = 1;
  double sim_duration = 1380.0, truth_until_s = 0.0;
  std::vector<double> starts;
  bool sweep = false;
  std::vector<Variant> variants;
  for (const auto& [k, v] : viwid::est::bench::ParseArgPairs(argc, argv, kUsage)) {
    if (k == "--validation") {
      std::vector<std::string> found;
      for (const fs::directory_entry& e : fs::directory_iterator(v)) {
        if (fs::exists(e.path() / "groundtruth.tum")) found.push_back(e.path().string());
      }
      std::sort(found.begin(), found.end());
      dirs.insert(dirs.end(), found.begin(), found.end());
    } else if (k == "--dir") {
      dirs.push_back(v);
    } else if (k == "--sim-seeds") {
      sim_seeds = std::atoi(v.c_str());
    } else if (k == "--sim-odometry") {
      sim_odometry = v;
    } else if (k == "--sim-duration") {
      sim_duration = std::atof(v.c_str());
    } else if (k == "--ambiguous") {
      ambiguous = v;
    } else if (k == "--config") {
      layers.push_back(viwid::est::bench::ReadText(v));
    } else if (k == "--set") {
      layers.push_back(v);
    } else if (k == "--sweep") {
      sweep = v == "1";
    } else if (k == "--inject") {
      inject = v;
    } else if (k == "--variant") {
      const size_t eq = v.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "--variant NAME=TEXT\n");
        return 2;
      }
      variants.push_back({v.substr(0, eq), v.substr(eq + 1)});
    } else if (k == "--jobs") {
      jobs = std::max(1, std::atoi(v.c_str()));
    } else if (k == "--dump") {
      g_dump_dir = v;
    } else if (k == "--csv") {
      csv_path = v;
    } else if (k == "--odometry-truth-until") {
      truth_until_s = std::atof(v.c_str());
      if (!(truth_until_s > 0.0)) {
        std::fprintf(stderr, "--odometry-truth-until: seconds > 0\n");
        return 2;
      }
    } else if (k == "--starts") {
      std::stringstream ss(v);
      for (std::string item; std::getline(ss, item, ',');) {
        char* end = nullptr;
        const double st = std::strtod(item.c_str(), &end);
        if (item.empty() || *end != '\0' || !(st >= 0.0)) {
          std::fprintf(stderr, "--starts: seconds >= 0, comma-separated\n");
          return 2;
        }
        starts.push_back(st);
      }
    } else if (k == "--surveyed-map") {
      g_surveyed_sigma_m = std::atof(v.c_str());
      if (!(g_surveyed_sigma_m > 0.0)) {
        std::fprintf(stderr, "--surveyed-map: a sigma in metres > 0\n");
        return 2;
      }
    } else {
      return viwid::est::bench::UnknownOption(k);
    }
  }
  viwid::est::bench::RequireOneOf("--sim-odometry", sim_odometry, {"vio", "wheel", "both"});
  viwid::est::bench::RequireOneOf("--ambiguous", ambiguous, {"auto", "yes", "no"});
  try {
    std::vector<BenchRun> runs;
    for (const std::string& d : dirs)
      runs.push_back(viwid::est::bench::LoadValidationDir(d, ambiguous));
    for (int s = 1; s <= sim_seeds; ++s) {
      if (sim_odometry != "wheel")
        runs.push_back(viwid::est::bench::SimulateOfficeRun("vio", s, sim_duration));
      if (sim_odometry != "vio")
        runs.push_back(viwid::est::bench::SimulateOfficeRun("wheel", s, sim_duration));
    }
    if (runs.empty()) {
      std::fprintf(stderr, "no runs: give --validation, --dir or --sim-seeds\n");
      return 2;
    }
    if (!starts.empty()) {
      std::vector<BenchRun> started;
      for (const BenchRun& r : runs) {
        for (double st : starts) started.push_back(viwid::est::bench::StartRunAt(r, st));
      }
      runs = std::move(started);
    }
    if (truth_until_s > 0.0) {
      for (BenchRun& r : runs) {
        const int n = viwid::est::bench::OdometryTruthUntil(&r, truth_until_s);
        std::fprintf(stderr, "%s: odometry is the truth for its first %d samples\n", r.name.c_str(),
                     n);
      }
    }
    if (!g_dump_dir.empty()) {
      // What the estimates are scored against, as the runs were given (after
      // --starts and --odometry-truth-until), for plots and diagnosis by time.
      for (const BenchRun& r : runs) {
        viwid::tool::WriteTum(g_dump_dir + "/" + r.name + "_groundtruth.tum", r.groundtruth);
        viwid::tool::WriteTum(g_dump_dir + "/" + r.name + "_odometry.tum", r.odometry);
      }
    }
    const std::string scratch = fs::temp_directory_path().string();
    std::FILE* csv = csv_path.empty() ? nullptr : std::fopen(csv_path.c_str(), "w");
    if (!inject.empty()) {
      const viwid::est::testing::BiasedStretch stretch =
          viwid::est::testing::BiasedStretch::Parse(inject);
      std::vector<BenchRun> injected = runs;
      std::vector<int> changed;
      for (BenchRun& r : injected)
        changed.push_back(viwid::est::bench::InjectBiasedStretch(&r, stretch));
      const std::vector<Variant> one = {{"defaults", ""}};
      const auto clean = RunAll(runs, one, layers, jobs, scratch);
      const auto inj = RunAll(injected, one, layers, jobs, scratch);
      std::vector<Result> c, j;
      for (size_t r = 0; r < runs.size(); ++r) {
        c.push_back(clean[r][0]);
        j.push_back(inj[r][0]);
      }
      PrintInjectTable(runs, changed, c, j, stretch.end_s());
      return 0;
    }
    if (sweep) variants = SweepVariants();
    if (variants.empty()) variants.push_back({"viwid", ""});
    const auto results = RunAll(runs, variants, layers, jobs, scratch);
    std::vector<RunScore> odometry;
    for (const BenchRun& r : runs)
      odometry.push_back(viwid::est::bench::ScoreTrajectory(r.groundtruth, r.odometry));
    PrintMainTable(runs, odometry, variants, results, csv);
    if (!sweep) PrintConsistencyTable(runs, variants, results);
    if (!starts.empty()) PrintSummary(runs, odometry, variants, results);
    if (sweep) PrintSweepTable(runs, variants, results);
    if (csv) std::fclose(csv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "viwid_bench_validation: %s\n", e.what());
    return 1;
  }
  return 0;
}
