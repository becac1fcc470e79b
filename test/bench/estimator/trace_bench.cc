// viwid_bench_estimator_trace: a diagnostic time series of one simulated run.
// What it writes and its options: kUsage below (also printed by --help).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_args.h"
#include "bench_config.h"
#include "sim_runner.h"
#include "validation_runs.h"
#include "viwid/daemon/pipeline_options.h"
#include "viwid/estimator/factors/marginal_prior_factor.h"
#include "viwid/estimator/smoother.h"
#include "viwid/io/config.h"
#include "viwid/tool/ap_map_io.h"
#include "viwid/tool/bearings_csv.h"
#include "viwid/tool/logging.h"
#include "viwid/tool/tum.h"

namespace {

const char* const kUsage =
    "viwid_bench_estimator_trace: one simulated office run through the\n"
    "Estimator with a time series for diagnosis (not run by ctest).\n"
    "\n"
    "Every --step seconds one CSV row: the online pose error, the odometry's,\n"
    "the yaw errors, and per AP its state (0 buffering, 1 immature, 2 mature,\n"
    "3 dormant), horizontal error and its x/y components, the estimated and the\n"
    "true bias, the ray-geometry σ, the number of fixed rays and of window\n"
    "representatives, and the share of its bearings in the last step that were\n"
    "in a bad stretch (simulator truth). AP life-cycle events (initialized,\n"
    "mature, demoted, moved by more than 0.5 m in one step) go to stderr.\n"
    "\n"
    "  viwid_bench_estimator_trace [--odometry vio|wheel] [--array square|linear]\n"
    "      [--seed N] [--duration S] [--config NAME] [--set key=value,...]\n"
    "      [--step S] [--out FILE.csv] [--yaw_rate_bias RAD_PER_S]\n"
    "      [--validation DIR] [--start S] [--inject AP:START_S:LEN_S:OFFSET_DEG]\n"
    "\n"
    "--validation DIR traces a validation-format directory (groundtruth.tum,\n"
    "odometry.tum, bearings.csv, aps.csv, meta.json) instead of a simulated run,\n"
    "with the daemon's default estimator options (front/back ambiguous when\n"
    "meta.json names a linear array); its bad-stretch share is unknown (0).\n"
    "Also per row: the estimated position (est_x, est_y), the true AP\n"
    "positions, and two diagnostics of the marginalization prior (what\n"
    "test/bench/estimator/trace_frame.py reads): the σ of a global rotation\n"
    "about z with the relative structure held, and the prior's pull on the\n"
    "heading from the current state (docs/estimator.md, \"Long runs\").\n"
    "--yaw_rate_bias (≥ 0) overrides the simulated VIO's constant yaw drift rate.\n"
    "--start S traces the run from S s on, its odometry re-zeroed to the truth there\n"
    "(viwid_bench_validation --starts); times in the CSV count from S.\n"
    "--inject offsets the bearings of the AP with that id (a MAC address for the\n"
    "simulator's) in [START_S, START_S + LEN_S) by OFFSET_DEG and raises their\n"
    "RSSI to -45 dBm at least, as viwid_bench_validation --inject does; they\n"
    "count as bad.\n";

namespace sim = viwid::sim;
namespace est = viwid::est;

double YawError(const Eigen::Isometry3d& truth, const Eigen::Isometry3d& estimate) {
  const Eigen::Matrix3d R = truth.linear().transpose() * estimate.linear();
  return std::atan2(R(1, 0), R(0, 0)) * 180.0 / M_PI;
}

int StateCode(const est::ApTrack& a) {
  switch (a.state) {
    case est::ApState::kBuffering:
      return 0;
    case est::ApState::kActive:
      return a.mature ? 2 : 1;
    case est::ApState::kDormant:
      return 3;
  }
  return -1;
}

// The marginalization prior against the global rotation about world z (the
// gauge direction of every bearing and odometry factor): the σ of the
// rotation with the relative structure held (gauge subspace rotation, x, y;
// it stays constant unless information on the gauge is gained or lost), and
// the rotation the prior alone would apply from the current state (its
// conditional minimum along that subspace).
struct GaugeDiagnostics {
  double rotation_sigma_deg = NAN;
  double pull_deg = NAN;
};

GaugeDiagnostics PriorGauge(const est::Smoother& s) {
  GaugeDiagnostics out;
  const est::MarginalPrior& pr = s.prior();
  const int n = pr.tangent_dim();
  if (n == 0 || pr.A.rows() == 0) return out;
  // Generators at the linearization points: δt = ω ẑ×t + v, δφ = ω/2 ẑ (left,
  // half angle) on poses, δx = ω ẑ×x + v on APs, nothing on biases.
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, 3);
  std::vector<const double*> params;
  for (size_t b = 0; b < pr.keys.size(); ++b) {
    const int o = pr.TangentOffset(b);
    const std::vector<double>& xb = pr.linearization_point[b];
    const est::BlockKey& key = pr.keys[b];
    if (key.kind == est::BlockKind::kPose || key.kind == est::BlockKind::kAp) {
      G(o, 0) = -xb[1];
      G(o + 1, 0) = xb[0];
      G(o, 1) = G(o + 1, 2) = 1.0;
      if (key.kind == est::BlockKind::kPose) G(o + 5, 0) = 0.5;
    }
    if (key.kind == est::BlockKind::kPose) {
      for (const est::Keyframe& kf : s.keyframes())
        if (kf.id == key.id) params.push_back(kf.x.data());
    } else if (key.kind == est::BlockKind::kAp) {
      params.push_back(s.aps()[key.id].x.data());
    } else {
      params.push_back(&s.aps()[key.id].bias);
    }
  }
  const Eigen::Matrix3d Hg = G.transpose() * pr.Information() * G;
  out.rotation_sigma_deg = std::sqrt(Hg.inverse()(0, 0)) * 180.0 / M_PI;
  std::unique_ptr<ceres::CostFunction> cost(est::MarginalPriorFactor::Create(pr));
  Eigen::VectorXd r(pr.A.rows());
  if (cost && params.size() == pr.keys.size() && cost->Evaluate(params.data(), r.data(), nullptr)) {
    const Eigen::Vector3d d = -Hg.inverse() * (G.transpose() * pr.A.transpose() * r);
    out.pull_deg = d[0] * 180.0 / M_PI;
  }
  return out;
}
// A validation-format directory as a SimulatedRun (truth, odometry, bearings,
// APs; no simulator diagnostics), so the trace below runs unchanged.
sim::SimulatedRun LoadValidationRun(const std::string& dir) {
  namespace tool = viwid::tool;
  sim::SimulatedRun run;
  const tool::Trajectory truth = tool::ReadTum(dir + "/groundtruth.tum");
  const tool::Trajectory odo = tool::ReadTum(dir + "/odometry.tum");
  if (truth.size() != odo.size()) throw std::runtime_error(dir + ": truth and odometry differ");
  for (size_t k = 0; k < odo.size(); ++k) {
    if (truth[k].t_ns != odo[k].t_ns) throw std::runtime_error(dir + ": times differ");
    run.truth.push_back({odo[k].t_ns, truth[k].pose});
    sim::OdometrySample o;
    o.t_ns = odo[k].t_ns;
    o.odom_T_body = odo[k].pose;
    run.odometry.push_back(o);
  }
  for (const tool::ApPosition& a : tool::ReadApCsv(dir + "/aps.csv")) {
    sim::SimulatedAp ap;
    ap.id = a.id;
    ap.position = a.position;
    run.aps.push_back(ap);
  }
  const bool ambiguous = est::bench::MetaNamesLinearArray(est::bench::ReadText(dir + "/meta.json"));
  for (const tool::CsvBearing& c : tool::ReadBearingsCsv(dir + "/bearings.csv")) {
    sim::SimulatedBearing b;
    b.t_ns = c.t_ns;
    b.ap_id = c.ap_id;
    b.azimuth_rad = c.azimuth_rad;
    b.rssi_dbm = c.rssi_dbm;
    b.front_back_ambiguous = ambiguous || c.front_back_ambiguous;
    b.ap_index = -1;
    for (size_t i = 0; i < run.aps.size(); ++i)
      if (run.aps[i].id == c.ap_id) b.ap_index = static_cast<int>(i);
    if (b.ap_index < 0) continue;  // not in aps.csv: cannot be scored
    run.bearings.push_back(b);
  }
  return run;
}

// The run from `start_s` after its first odometry sample on (--start), the
// odometry re-expressed to equal the truth there (as
// viwid_bench_validation --starts does): the estimator starts at another
// place and time of the same run.
void StartAt(sim::SimulatedRun* run, double start_s) {
  if (run->odometry.empty()) throw std::runtime_error("--start: the run has no odometry");
  const int64_t start_ns = run->odometry.front().t_ns + static_cast<int64_t>(start_s * 1e9);
  size_t k = 0;
  while (k < run->odometry.size() && run->odometry[k].t_ns < start_ns) ++k;
  if (k >= run->odometry.size()) throw std::runtime_error("--start: after the end of the run");
  const Eigen::Isometry3d world_T_odom =
      run->truth[k].world_T_body * run->odometry[k].odom_T_body.inverse();
  run->truth.erase(run->truth.begin(), run->truth.begin() + static_cast<std::ptrdiff_t>(k));
  run->odometry.erase(run->odometry.begin(),
                      run->odometry.begin() + static_cast<std::ptrdiff_t>(k));
  for (sim::OdometrySample& o : run->odometry) o.odom_T_body = world_T_odom * o.odom_T_body;
  run->odometry.front().increment_covariance.reset();  // its predecessor is gone
  run->bearings.erase(
      run->bearings.begin(),
      std::find_if(run->bearings.begin(), run->bearings.end(),
                   [&](const sim::SimulatedBearing& b) { return b.t_ns >= start_ns; }));
}

// Feeds the run in the daemon's order (daemon/src/pipeline.cc): the pose of
// an odometry sample is published before the sample goes in (before its
// solve), and a bearing goes in once odometry is `lateness_ns` past it.
// The trace of a validation run then shows what viwid_bench_validation and
// `viwid run` score.
void FeedLikeDaemon(const sim::SimulatedRun& run, est::Estimator* e, int64_t lateness_ns,
                    const std::function<void(size_t, const est::PoseOutput&, double)>& on_sample) {
  size_t bi = 0;
  for (size_t k = 0; k < run.odometry.size(); ++k) {
    const est::OdometrySample o = est::testing::ToOdometry(run.odometry[k]);
    const est::PoseOutput published = e->CorrectedPose(o);
    e->AddOdometry(o);
    for (; bi < run.bearings.size() && run.bearings[bi].t_ns <= o.t_ns - lateness_ns; ++bi) {
      e->AddBearing(est::testing::ToBearing(run.bearings[bi]));
    }
    on_sample(k, published, 0.0);
  }
}

}  // namespace

int Run(int argc, char** argv) {
  std::string odometry = "vio", array = "square", config = "viwid", overrides, out = "trace.csv",
              validation, inject;
  double duration = 1380.0, step = 1.0, yaw_rate_bias = -1.0, start = 0.0;
  uint64_t seed = 1;
  for (const auto& [k, v] : est::bench::ParseArgPairs(argc, argv, kUsage)) {
    if (k == "--odometry")
      odometry = v;
    else if (k == "--array")
      array = v;
    else if (k == "--seed")
      seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--duration")
      duration = std::atof(v.c_str());
    else if (k == "--config")
      config = v;
    else if (k == "--set")
      overrides = v;
    else if (k == "--step")
      step = std::atof(v.c_str());
    else if (k == "--out")
      out = v;
    else if (k == "--yaw_rate_bias")
      yaw_rate_bias = std::atof(v.c_str());
    else if (k == "--validation")
      validation = v;
    else if (k == "--start")
      start = std::atof(v.c_str());
    else if (k == "--inject")
      inject = v;
    else
      return est::bench::UnknownOption(k);
  }
  if (!(start >= 0.0)) {
    std::fprintf(stderr, "--start: seconds >= 0\n");
    return 2;
  }
  est::bench::RequireOneOf("--odometry", odometry, {"vio", "wheel"});
  est::bench::RequireOneOf("--array", array, {"square", "linear"});
  sim::ScenarioConfig sc = sim::OfficeScenario(
      odometry == "wheel" ? sim::OdometryKind::kWheelLike : sim::OdometryKind::kVioLike, duration,
      seed);
  if (array == "linear") sc.SetArray(sim::ArrayKind::kLinear);
  if (yaw_rate_bias >= 0.0) sc.odometry.vio.yaw_rate_bias_rad_per_s = yaw_rate_bias;
  sim::SimulatedRun run = validation.empty() ? sim::Simulate(sc) : LoadValidationRun(validation);
  if (start > 0.0) StartAt(&run, start);
  if (!inject.empty()) {
    const est::testing::BiasedStretch stretch = est::testing::BiasedStretch::Parse(inject);
    const int changed = est::testing::InjectBiasedStretch(&run, stretch);
    std::fprintf(stderr, "injected: %d bearings of AP %s\n", changed, stretch.ap_id.c_str());
  }
  // A validation run starts from the daemon's defaults (what viwid run
  // uses), not the bench's own; --config then changes what it names.
  viwid::daemon::PipelineOptions po;
  if (!validation.empty()) {
    std::string error;
    if (!viwid::daemon::MakePipelineOptions(viwid::io::DefaultDaemonConfig(), &po, &error))
      throw std::runtime_error(error);
  }
  est::bench::Config c =
      est::bench::MakeConfig(config, run, validation.empty() ? nullptr : &po.estimator);
  est::bench::ApplyOverrides(overrides, &c);
  est::Estimator e(c.options, c.tuning);

  for (size_t i = 0; i < run.aps.size(); ++i) {
    std::fprintf(stderr, "AP%zu true %.3f %.3f %.3f bias %.2f deg\n", i, run.aps[i].position.x(),
                 run.aps[i].position.y(), run.aps[i].position.z(),
                 run.aps[i].bias_rad * 180.0 / M_PI);
  }
  std::ofstream f(out);
  f << "t,x,y,err,odo_err,yaw_err,odo_yaw_err,est_x,est_y";
  for (size_t i = 0; i < run.aps.size(); ++i) {
    for (const char* col : {"state", "err", "dx", "dy", "bias", "true_bias", "sigma", "rays",
                            "reps", "bad", "true_x", "true_y"}) {
      f << ",ap" << i << "_" << col;
    }
  }
  f << ",prior_rot_cond_deg,prior_rot_pull_deg";
  f << "\n";
  const int64_t t0 = run.odometry.front().t_ns;
  double next = 0.0;
  std::vector<int> last_state(run.aps.size(), -1);
  std::vector<Eigen::Vector2d> last_xy(run.aps.size(), Eigen::Vector2d::Zero());
  std::vector<int> bad(run.aps.size(), 0), total(run.aps.size(), 0);
  size_t scanned = 0;
  std::vector<double> err, odo;
  const auto on_sample = [&](size_t k, const est::PoseOutput& p, double) {
    const Eigen::Isometry3d& truth = run.truth[k].world_T_body;
    err.push_back((p.map_T_body.translation() - truth.translation()).head<2>().norm());
    odo.push_back(
        (run.odometry[k].odom_T_body.translation() - truth.translation()).head<2>().norm());
    const double t = 1e-9 * static_cast<double>(run.odometry[k].t_ns - t0);
    for (; scanned < run.bearings.size() && run.bearings[scanned].t_ns <= run.odometry[k].t_ns;
         ++scanned) {
      const sim::SimulatedBearing& b = run.bearings[scanned];
      ++total[b.ap_index];
      bad[b.ap_index] += b.in_bad_stretch ? 1 : 0;
    }
    if (t < next) return;
    next += step;
    f << t << "," << truth.translation().x() << "," << truth.translation().y() << "," << err.back()
      << "," << odo.back() << "," << YawError(truth, p.map_T_body) << ","
      << YawError(truth, run.odometry[k].odom_T_body) << "," << p.map_T_body.translation().x()
      << "," << p.map_T_body.translation().y();
    std::vector<int> reps(run.aps.size(), 0);
    const est::Smoother& s = e.smoother();
    for (const est::Keyframe& kf : s.keyframes()) {
      std::vector<bool> seen(run.aps.size(), false);
      for (const est::RawBearing& b : kf.bearings) {
        const std::string& id = s.aps()[b.ap].id;
        for (size_t i = 0; i < run.aps.size(); ++i) {
          if (run.aps[i].id == id && !seen[i]) {
            seen[i] = true;
            ++reps[i];
          }
        }
      }
    }
    for (size_t i = 0; i < run.aps.size(); ++i) {
      const est::ApTrack* a = nullptr;
      for (const est::ApTrack& t2 : s.aps()) {
        if (t2.id == run.aps[i].id) a = &t2;
      }
      const double bad_share = total[i] > 0 ? static_cast<double>(bad[i]) / total[i] : 0.0;
      bad[i] = total[i] = 0;
      if (a == nullptr) {
        f << ",-1,nan,nan,nan,nan," << run.aps[i].bias_rad * 180.0 / M_PI << ",nan,0,0,"
          << bad_share << "," << run.aps[i].position.x() << "," << run.aps[i].position.y();
        continue;
      }
      const Eigen::Vector2d xy(a->x[0], a->x[1]);
      const Eigen::Vector2d d = xy - run.aps[i].position.head<2>();
      const int state = StateCode(*a);
      f << "," << state << "," << d.norm() << "," << d.x() << "," << d.y() << ","
        << a->bias * 180.0 / M_PI << "," << run.aps[i].bias_rad * 180.0 / M_PI << ","
        << a->ray_sigma_m << "," << a->fixed_rays.size() << "," << reps[i] << "," << bad_share
        << "," << run.aps[i].position.x() << "," << run.aps[i].position.y();
      if (state != last_state[i]) {
        std::fprintf(stderr, "t=%7.1f AP%zu state %d -> %d, error %.2f m, sigma %.2f m\n", t, i,
                     last_state[i], state, d.norm(), a->ray_sigma_m);
      } else if (state > 0 && (xy - last_xy[i]).norm() > 0.5) {
        std::fprintf(stderr, "t=%7.1f AP%zu moved %.2f m, error %.2f m\n", t, i,
                     (xy - last_xy[i]).norm(), d.norm());
      }
      last_state[i] = state;
      last_xy[i] = xy;
    }
    const GaugeDiagnostics g = PriorGauge(s);
    f << "," << g.rotation_sigma_deg << "," << g.pull_deg;
    f << "\n";
  };
  if (validation.empty()) {
    est::testing::Feed(run, &e, on_sample);
  } else {
    const double lateness_s = viwid::io::DefaultDaemonConfig().limits().reorder_lateness_s();
    FeedLikeDaemon(run, &e, static_cast<int64_t>(lateness_s * 1e9), on_sample);
  }
  const est::EstimatorStats st = e.Stats();
  std::printf(
      "online median %.3f p90 %.3f max %.3f | odometry median %.3f p90 %.3f max %.3f | gated %llu "
      "solves %llu\n",
      est::testing::Percentile(err, 0.5), est::testing::Percentile(err, 0.9),
      est::testing::Percentile(err, 1.0), est::testing::Percentile(odo, 0.5),
      est::testing::Percentile(odo, 0.9), est::testing::Percentile(odo, 1.0),
      static_cast<unsigned long long>(st.bearings_gated),
      static_cast<unsigned long long>(st.solves));
  return 0;
}

int main(int argc, char** argv) {
  viwid::tool::InitToolLogging(argv[0]);  // Ceres' warnings counted, not interleaved
  return est::bench::RunReportingErrors([&] { return Run(argc, argv); });
}
