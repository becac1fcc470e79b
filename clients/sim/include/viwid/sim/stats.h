// Statistics of a simulated run, as DESIGN §6 measures real data: bearing
// error distribution and time structure, odometry-only error, and where the
// AP's smoothed RSSI peaks. Used by the tests, viwid_sim_stats and
// docs/simulator.md.
#pragma once

#include <cstddef>
#include <vector>

#include "viwid/sim/scenario.h"

namespace viwid::sim {

// Percentile p in [0, 100] by linear interpolation; NaN if empty.
double Percentile(std::vector<double> values, double p);

struct BearingErrorStats {
  size_t count = 0;
  // |error| in degrees (error as in SimulatedBearing::error_rad).
  double median_deg = 0, p80_deg = 0, p90_deg = 0, p99_deg = 0;
  double frac_over_20 = 0, frac_over_45 = 0;
  // Pearson correlation of successive signed errors of one AP (pairs closer
  // than 0.5 s), pooled over APs, and per AP.
  double lag1_correlation = 0;
  std::vector<double> lag1_per_ap;
  std::vector<double> bias_deg_per_ap;                     // median signed error per AP
  std::vector<double> rate_hz_per_ap;                      // 1 / median interval between updates
  double bad_fraction = 0;                                 // share of bearings inside a bad stretch
  double bad_error_median_deg = 0, bad_error_p90_deg = 0;  // |error| inside bad stretches
  // Bad stretches as seen in the emitted bearings (runs of in_bad_stretch;
  // duration = last − first + one update interval).
  double bad_median_s = 0, bad_p90_s = 0, bad_max_s = 0;
  size_t bad_count = 0;
  // Runs of |error| > 20° (what one measures on real data without the hidden state).
  double run20_median_s = 0, run20_max_s = 0;
  // Linear arrays: |front-folded truth| beyond 75° / 60°.
  size_t count_beyond_75 = 0;
  double frac_over_45_beyond_75 = 0;
  size_t count_beyond_60 = 0;
  double frac_mirrored_beyond_60 = 0;
  // Bearings with |front-folded truth| ≤ 60° (where a linear array behaves
  // like a square one).
  double within_60_median_deg = 0, within_60_p90_deg = 0, within_60_frac_over_45 = 0;
};
BearingErrorStats ComputeBearingStats(const std::vector<SimulatedBearing>& bearings, int num_aps);

struct TrajectoryErrorStats {
  size_t count = 0;
  double median_m = 0, p90_m = 0, p99_m = 0, max_m = 0, final_m = 0;
  double yaw_median_deg = 0, yaw_max_deg = 0;
  double path_length_m = 0;
  // Drift per distance: translation error of the odometry increment over
  // path segments of segment_m (start frame), divided by segment_m.
  double segment_m = 10.0;
  double drift_median_pct = 0, drift_p90_pct = 0;
};
// Odometry alone against truth, XY, unaligned (frames coincide at the start).
TrajectoryErrorStats ComputeOdometryStats(const SimulatedRun& run, double segment_m = 10.0);

struct RssiPeakStats {
  // Per AP (NaN when never heard): distance from the AP to the array position
  // where the AP's smoothed RSSI peaked over the whole run (global) and where
  // it first passed a maximum followed by a drop of drop_db (online rule).
  std::vector<double> global_xy_m, global_3d_m;
  std::vector<double> first_xy_m;
};
RssiPeakStats ComputeRssiPeakStats(const SimulatedRun& run, double smoothing_s = 2.0,
                                   double drop_db = 3.0);

}  // namespace viwid::sim
