#include "sim_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Geometry>

#include "viwid/estimator/smoother.h"

namespace viwid::est::testing {

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(idx));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

TrajectoryScore ScoreTrajectory(const std::vector<Eigen::Isometry3d>& truth,
                                const std::vector<Eigen::Isometry3d>& estimate) {
  TrajectoryScore s;
  const size_t n = std::min(truth.size(), estimate.size());
  s.samples = n;
  if (n == 0) return s;
  std::vector<double> exy, eyaw, exy_al;
  // Dynamic sizes: GCC 12 reports a false stringop-overread inside umeyama for 2xN.
  Eigen::MatrixXd src(2, n), dst(2, n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d = (estimate[i].translation() - truth[i].translation()).head<2>();
    exy.push_back(d.norm());
    const Eigen::Matrix3d R = truth[i].linear().transpose() * estimate[i].linear();
    eyaw.push_back(std::abs(std::atan2(R(1, 0), R(0, 0))) * 180.0 / M_PI);
    src.col(static_cast<long>(i)) = estimate[i].translation().head<2>();
    dst.col(static_cast<long>(i)) = truth[i].translation().head<2>();
  }
  const Eigen::MatrixXd T = Eigen::umeyama(src, dst, false);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p = T.topLeftCorner(2, 2) * src.col(static_cast<long>(i)) + T.topRightCorner(2, 1);
    exy_al.push_back((p - dst.col(static_cast<long>(i))).norm());
  }
  s.median_xy_m = Percentile(exy, 0.5);
  s.p90_xy_m = Percentile(exy, 0.9);
  s.max_xy_m = Percentile(exy, 1.0);
  s.median_xy_aligned_m = Percentile(exy_al, 0.5);
  s.p90_xy_aligned_m = Percentile(exy_al, 0.9);
  s.median_yaw_deg = Percentile(eyaw, 0.5);
  s.p90_yaw_deg = Percentile(eyaw, 0.9);
  return s;
}

BearingMeasurement ToBearing(const sim::SimulatedBearing& sb) {
  BearingMeasurement b;
  b.t_ns = sb.t_ns;
  b.ap_id = sb.ap_id;
  b.azimuth_rad = sb.azimuth_rad;
  b.rssi_dbm = sb.rssi_dbm;
  b.front_back_ambiguous = sb.front_back_ambiguous;
  return b;
}

OdometrySample ToOdometry(const sim::OdometrySample& s) {
  OdometrySample o;
  o.t_ns = s.t_ns;
  o.odom_T_body = s.odom_T_body;
  o.increment_covariance = s.increment_covariance;
  return o;
}

void Feed(const sim::SimulatedRun& run, Estimator* est,
          const std::function<void(size_t, const PoseOutput&, double)>& on_sample) {
  size_t bi = 0;
  for (size_t k = 0; k < run.odometry.size(); ++k) {
    const sim::OdometrySample& s = run.odometry[k];
    while (bi < run.bearings.size() && run.bearings[bi].t_ns <= s.t_ns) {
      est->AddBearing(ToBearing(run.bearings[bi++]));
    }
    const OdometrySample o = ToOdometry(s);
    const auto t0 = std::chrono::steady_clock::now();
    const PoseOutput p = est->AddOdometry(o);
    const auto t1 = std::chrono::steady_clock::now();
    on_sample(k, p, std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
}

EstimatorOptions OptionsFor(const sim::SimulatedRun& run) {
  EstimatorOptions o;
  o.body_T_array = run.body_T_array;
  return o;
}

RunResult RunScenario(const sim::SimulatedRun& run, const EstimatorOptions& options,
                      const EstimatorTuning& tuning, int batch_final_iterations) {
  RunResult out;
  Estimator est(options, tuning);
  std::vector<Eigen::Isometry3d> truth, online, odo;
  truth.reserve(run.odometry.size());
  online.reserve(run.odometry.size());
  uint64_t solves = 0;
  const auto t0 = std::chrono::steady_clock::now();
  Feed(run, &est, [&](size_t k, const PoseOutput& p, double) {
    const EstimatorStats st = est.Stats();
    if (st.solves != solves) {
      solves = st.solves;
      out.solve_ms.push_back(st.last_solve_ms);
    }
    out.max_prior_dim = std::max<uint64_t>(out.max_prior_dim, st.prior_dimension);
    truth.push_back(run.truth[k].world_T_body);
    online.push_back(p.map_T_body);
    odo.push_back(run.odometry[k].odom_T_body);
  });
  if (batch_final_iterations > 0) est.SolveFully(batch_final_iterations);
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.online = ScoreTrajectory(truth, online);
  out.odometry = ScoreTrajectory(truth, odo);
  std::vector<Eigen::Isometry3d> kf_truth, kf_est;
  for (const auto& [t, T] : est.WindowPoses()) {
    kf_truth.push_back(run.trajectory.PoseAt(t));
    kf_est.push_back(T);
  }
  out.keyframes = ScoreTrajectory(kf_truth, kf_est);
  if (tuning.log_marginalized_poses) {
    std::vector<Eigen::Isometry3d> fl_truth, fl_est;
    for (const auto& [t, T] : est.smoother().marginalized_poses()) {
      fl_truth.push_back(run.trajectory.PoseAt(t));
      fl_est.push_back(T);
    }
    fl_truth.insert(fl_truth.end(), kf_truth.begin(), kf_truth.end());
    fl_est.insert(fl_est.end(), kf_est.begin(), kf_est.end());
    out.fixed_lag = ScoreTrajectory(fl_truth, fl_est);
  }
  out.stats = est.Stats();
  for (const ApEstimate& e : est.ApMap()) {
    if (e.state == ApState::kBuffering) continue;
    for (const sim::SimulatedAp& a : run.aps) {
      if (a.id == e.ap_id) out.ap_errors_m.push_back((e.position - a.position).head<2>().norm());
    }
  }
  out.aps_initialized = static_cast<int>(out.ap_errors_m.size());
  return out;
}

}  // namespace viwid::est::testing
