// Run statistics (see stats.h).
#include "viwid/sim/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace viwid::sim {
namespace {

constexpr double kRad2Deg = 180.0 / M_PI;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMaxPairGapS = 0.5;

double Seconds(int64_t ns) { return static_cast<double>(ns) * 1e-9; }

// Per AP: indices into the bearing list, in time order.
std::vector<std::vector<size_t>> ByAp(const std::vector<SimulatedBearing>& b, int num_aps) {
  std::vector<std::vector<size_t>> out(static_cast<size_t>(std::max(num_aps, 0)));
  for (size_t i = 0; i < b.size(); ++i) {
    if (b[i].ap_index >= 0 && b[i].ap_index < num_aps)
      out[static_cast<size_t>(b[i].ap_index)].push_back(i);
  }
  return out;
}

// Durations of runs where pred holds for consecutive updates of one AP (a gap
// longer than 1 s ends a run).
template <typename Pred>
std::vector<double> RunDurations(const std::vector<SimulatedBearing>& b,
                                 const std::vector<size_t>& idx, double interval, Pred pred) {
  std::vector<double> runs;
  size_t start = 0;
  bool in = false;
  for (size_t k = 0; k <= idx.size(); ++k) {
    const bool cont = k < idx.size() && pred(b[idx[k]]) &&
                      (!in || Seconds(b[idx[k]].t_ns - b[idx[k - 1]].t_ns) < 1.0);
    if (in && !cont) {
      runs.push_back(Seconds(b[idx[k - 1]].t_ns - b[idx[start]].t_ns) + interval);
      in = false;
    }
    if (!in && k < idx.size() && pred(b[idx[k]])) {
      in = true;
      start = k;
    }
  }
  return runs;
}

double Correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  if (n < 3) return kNaN;
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : kNaN;
}

double Fraction(size_t num, size_t den) { return den ? static_cast<double>(num) / den : kNaN; }

}  // namespace

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(p, 0.0, 100.0) / 100.0 * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

BearingErrorStats ComputeBearingStats(const std::vector<SimulatedBearing>& bearings, int num_aps) {
  BearingErrorStats s;
  s.count = bearings.size();
  std::vector<double> abs_deg, bad_deg, within60_deg;
  abs_deg.reserve(bearings.size());
  size_t over20 = 0, over45 = 0, bad = 0;
  size_t n75 = 0, n75_over45 = 0, n60 = 0, n60_mirror = 0, n_within60_over45 = 0;
  for (const SimulatedBearing& b : bearings) {
    const double e = std::abs(b.error_rad) * kRad2Deg;
    abs_deg.push_back(e);
    over20 += e > 20.0;
    over45 += e > 45.0;
    bad += b.in_bad_stretch;
    if (b.in_bad_stretch) bad_deg.push_back(e);
    const double folded = std::abs(FoldFront(b.true_azimuth_rad)) * kRad2Deg;
    if (folded > 75.0) {
      ++n75;
      n75_over45 += e > 45.0;
    }
    if (folded > 60.0) {
      ++n60;
      n60_mirror += b.mirrored;
    } else {
      within60_deg.push_back(e);
      n_within60_over45 += e > 45.0;
    }
  }
  s.median_deg = Percentile(abs_deg, 50);
  s.p80_deg = Percentile(abs_deg, 80);
  s.p90_deg = Percentile(abs_deg, 90);
  s.p99_deg = Percentile(abs_deg, 99);
  s.frac_over_20 = Fraction(over20, s.count);
  s.frac_over_45 = Fraction(over45, s.count);
  s.bad_fraction = Fraction(bad, s.count);
  s.bad_error_median_deg = Percentile(bad_deg, 50);
  s.bad_error_p90_deg = Percentile(bad_deg, 90);
  s.count_beyond_75 = n75;
  s.frac_over_45_beyond_75 = Fraction(n75_over45, n75);
  s.count_beyond_60 = n60;
  s.frac_mirrored_beyond_60 = Fraction(n60_mirror, n60);
  s.within_60_median_deg = Percentile(within60_deg, 50);
  s.within_60_p90_deg = Percentile(within60_deg, 90);
  s.within_60_frac_over_45 = Fraction(n_within60_over45, within60_deg.size());

  std::vector<double> px, py, bad_runs, runs20;
  for (const std::vector<size_t>& idx : ByAp(bearings, num_aps)) {
    std::vector<double> ax, ay, signed_deg, gaps;
    for (size_t k = 0; k < idx.size(); ++k) {
      const SimulatedBearing& b = bearings[idx[k]];
      signed_deg.push_back(b.error_rad * kRad2Deg);
      if (k == 0) continue;
      const SimulatedBearing& a = bearings[idx[k - 1]];
      const double gap = Seconds(b.t_ns - a.t_ns);
      gaps.push_back(gap);
      if (gap < kMaxPairGapS) {
        ax.push_back(a.error_rad);
        ay.push_back(b.error_rad);
      }
    }
    px.insert(px.end(), ax.begin(), ax.end());
    py.insert(py.end(), ay.begin(), ay.end());
    s.lag1_per_ap.push_back(Correlation(ax, ay));
    s.bias_deg_per_ap.push_back(Percentile(signed_deg, 50));
    const double interval = Percentile(gaps, 50);
    s.rate_hz_per_ap.push_back(interval > 0 ? 1.0 / interval : kNaN);
    const double step = std::isfinite(interval) ? interval : 0.0;
    const auto b_runs = RunDurations(bearings, idx, step,
                                     [](const SimulatedBearing& b) { return b.in_bad_stretch; });
    const auto r20 = RunDurations(bearings, idx, step, [](const SimulatedBearing& b) {
      return std::abs(b.error_rad) > 20.0 / kRad2Deg;
    });
    bad_runs.insert(bad_runs.end(), b_runs.begin(), b_runs.end());
    runs20.insert(runs20.end(), r20.begin(), r20.end());
  }
  s.lag1_correlation = Correlation(px, py);
  s.bad_count = bad_runs.size();
  s.bad_median_s = Percentile(bad_runs, 50);
  s.bad_p90_s = Percentile(bad_runs, 90);
  s.bad_max_s = Percentile(bad_runs, 100);
  s.run20_median_s = Percentile(runs20, 50);
  s.run20_max_s = Percentile(runs20, 100);
  return s;
}

TrajectoryErrorStats ComputeOdometryStats(const SimulatedRun& run, double segment_m) {
  TrajectoryErrorStats s;
  s.segment_m = segment_m;
  const size_t n = std::min(run.truth.size(), run.odometry.size());
  std::vector<double> err, yaw, along(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Isometry3d& T = run.truth[i].world_T_body;
    const Eigen::Isometry3d& O = run.odometry[i].odom_T_body;
    err.push_back((T.translation() - O.translation()).head<2>().norm());
    const Eigen::Matrix3d dR = T.linear().transpose() * O.linear();
    yaw.push_back(std::abs(std::atan2(dR(1, 0), dR(0, 0))) * kRad2Deg);
    if (i > 0) {
      s.path_length_m +=
          (T.translation() - run.truth[i - 1].world_T_body.translation()).head<2>().norm();
    }
    along[i] = s.path_length_m;
  }
  // Segments starting every ~1 m of path.
  std::vector<double> drift;
  double next_start = 0.0;
  size_t j = 0;
  for (size_t i = 0; i < n && segment_m > 0; ++i) {
    if (along[i] < next_start) continue;
    next_start = along[i] + 1.0;
    j = std::max(j, i);
    while (j < n && along[j] - along[i] < segment_m) ++j;
    if (j >= n) break;
    const Eigen::Isometry3d dt = run.truth[i].world_T_body.inverse() * run.truth[j].world_T_body;
    const Eigen::Isometry3d dodo =
        run.odometry[i].odom_T_body.inverse() * run.odometry[j].odom_T_body;
    drift.push_back(100.0 * (dodo.translation() - dt.translation()).norm() / (along[j] - along[i]));
  }
  s.drift_median_pct = Percentile(drift, 50);
  s.drift_p90_pct = Percentile(drift, 90);
  s.count = n;
  if (n == 0) return s;
  s.median_m = Percentile(err, 50);
  s.p90_m = Percentile(err, 90);
  s.p99_m = Percentile(err, 99);
  s.max_m = Percentile(err, 100);
  s.final_m = err.back();
  s.yaw_median_deg = Percentile(yaw, 50);
  s.yaw_max_deg = Percentile(yaw, 100);
  return s;
}

RssiPeakStats ComputeRssiPeakStats(const SimulatedRun& run, double smoothing_s, double drop_db) {
  RssiPeakStats s;
  const int num_aps = static_cast<int>(run.aps.size());
  const auto by_ap = ByAp(run.bearings, num_aps);
  for (int a = 0; a < num_aps; ++a) {
    const std::vector<size_t>& idx = by_ap[static_cast<size_t>(a)];
    const Eigen::Vector3d& ap = run.aps[static_cast<size_t>(a)].position;
    // Trailing mean over smoothing_s (what a robot can compute online).
    // Windows that do not span most of smoothing_s (the first samples after
    // the AP comes into hearing) are not averages yet: -inf.
    std::vector<double> smooth(idx.size(), -std::numeric_limits<double>::infinity());
    double sum = 0.0;
    size_t lo = 0;
    for (size_t k = 0; k < idx.size(); ++k) {
      sum += run.bearings[idx[k]].rssi_dbm;
      while (Seconds(run.bearings[idx[k]].t_ns - run.bearings[idx[lo]].t_ns) > smoothing_s) {
        sum -= run.bearings[idx[lo++]].rssi_dbm;
      }
      const bool full =
          Seconds(run.bearings[idx[k]].t_ns - run.bearings[idx[lo]].t_ns) >= 0.75 * smoothing_s &&
          k - lo + 1 >= 5;
      if (full) smooth[k] = sum / static_cast<double>(k - lo + 1);
    }
    auto array_at = [&](size_t k) -> Eigen::Vector3d {
      return (run.trajectory.PoseAt(run.bearings[idx[k]].t_ns) * run.body_T_array).translation();
    };
    if (idx.empty() || !std::isfinite(*std::max_element(smooth.begin(), smooth.end()))) {
      s.global_xy_m.push_back(kNaN);
      s.global_3d_m.push_back(kNaN);
      s.first_xy_m.push_back(kNaN);
      continue;
    }
    const size_t best =
        static_cast<size_t>(std::max_element(smooth.begin(), smooth.end()) - smooth.begin());
    const Eigen::Vector3d p = array_at(best);
    s.global_xy_m.push_back((p - ap).head<2>().norm());
    s.global_3d_m.push_back((p - ap).norm());
    // First maximum followed by a drop of drop_db before it is exceeded.
    double first = kNaN;
    size_t peak = 0;
    for (size_t k = 1; k < idx.size(); ++k) {
      if (!std::isfinite(smooth[k])) continue;
      if (smooth[k] > smooth[peak]) {
        peak = k;
      } else if (smooth[peak] - smooth[k] >= drop_db) {
        first = (array_at(peak) - ap).head<2>().norm();
        break;
      }
    }
    s.first_xy_m.push_back(first);
  }
  return s;
}

}  // namespace viwid::sim
