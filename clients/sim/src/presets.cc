// Calibrated defaults and the built-in scenarios. The numbers are the result
// of the calibration in docs/simulator.md (reproduce with viwid_sim_stats).
#include <cmath>

#include "viwid/sim/scenario.h"

namespace viwid::sim {
namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

const char* ToString(OdometryKind k) {
  switch (k) {
    case OdometryKind::kPerfect:
      return "perfect";
    case OdometryKind::kVioLike:
      return "vio";
    case OdometryKind::kWheelLike:
      return "wheel";
  }
  return "?";
}
const char* ToString(ArrayKind k) {
  switch (k) {
    case ArrayKind::kSquare:
      return "square";
    case ArrayKind::kLinear:
      return "linear";
  }
  return "?";
}
const char* ToString(PathKind k) {
  switch (k) {
    case PathKind::kOffice:
      return "office";
    case PathKind::kRectangleLoop:
      return "rectangle";
  }
  return "?";
}

VioOdometrySpec OdometrySpec::CalibratedVio() {
  VioOdometrySpec s;
  s.yaw_random_walk_rad_per_sqrt_s = 0.003;  // 0.17°/√s
  s.yaw_rate_bias_rad_per_s = 7e-5;          // 0.24°/min
  s.scale_error = 0.003;
  s.translation_random_walk_m_per_sqrt_m = 0.028;
  s.z_random_walk_m_per_sqrt_m = 0.003;
  return s;
}

WheelOdometrySpec OdometrySpec::CalibratedWheel() {
  WheelOdometrySpec s;
  s.scale_error = 0.018;
  s.wheelbase_error = 0.015;
  s.yaw_error_per_m = 0.001;
  s.translation_noise_per_sqrt_m = 0.02;
  s.yaw_noise_per_sqrt_m = 0.003;
  s.yaw_noise_per_sqrt_rad = 0.005;
  return s;
}

Eigen::Isometry3d ArraySpec::DefaultMount() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.0, 0.0, 0.4);
  return T;
}

BearingErrorSpec BearingErrorSpec::ForArray(ArrayKind kind) {
  BearingErrorSpec s;
  s.bias_min_rad = 3.0 * kDeg;
  s.bias_max_rad = 7.0 * kDeg;
  s.core_sigma_rad = 6.5 * kDeg;
  s.core_rho = 0.9;
  s.good_mean_s = 5.5;
  s.bad_median_s = 0.5;
  s.bad_log_sigma = 1.2;
  s.bad_max_s = 12.0;
  s.bad_offset_median_rad = 33.0 * kDeg;
  s.bad_offset_log_sigma = 0.45;
  s.bad_wild_fraction = 0.08;
  s.bad_wild_min_rad = 90.0 * kDeg;
  s.bad_wild_max_rad = 180.0 * kDeg;
  s.reflection_fraction = 0.5;
  s.bad_drift_rad_per_sqrt_s = 5.0 * kDeg;
  s.bad_noise_rad = 4.0 * kDeg;
  // Linear-array effects (ignored by a square array): beyond 60° from
  // broadside an extra error towards broadside grows to σ 100° at end-fire
  // (more than half of the errors beyond 75° exceed 45°), and one AP in four
  // reports the mirrored angle beyond 60° in runs of ~2 s.
  s.linear_degrade_start_rad = 60.0 * kDeg;
  s.linear_degrade_max_sigma_rad = 100.0 * kDeg;
  s.linear_degrade_power = 1.5;
  s.linear_degrade_rho = 0.9;
  s.linear_mirror_start_rad = 60.0 * kDeg;
  s.linear_mirror_ap_fraction = 0.25;
  s.linear_mirror_probability = 0.1;
  s.linear_mirror_mean_s = 2.0;
  (void)kind;
  return s;
}

void ScenarioConfig::SetArray(ArrayKind kind) {
  array.kind = kind;
  bearing = BearingErrorSpec::ForArray(kind);
}

ScenarioConfig OfficeScenario(OdometryKind kind, double duration_s, uint64_t seed) {
  ScenarioConfig c;
  c.name = "office";
  c.floor = FloorSpec{};  // 20 x 25 m, corridors ~10 m apart, 8 rooms
  // Near the ceiling, about one per 10 m: two in corridors, one in a room,
  // one at a corridor end.
  c.aps = {
      {"02:00:00:00:00:01", {1.6, 6.5, 2.6}},
      {"02:00:00:00:00:02", {13.5, 12.9, 2.9}},
      {"02:00:00:00:00:03", {5.5, 16.5, 2.7}},
      {"02:00:00:00:00:04", {18.4, 21.5, 2.8}},
  };
  c.duration_s = duration_s;
  c.odometry.kind = kind;
  c.seed = seed;
  return c;
}

ScenarioConfig LongOfficeScenario(OdometryKind kind, uint64_t seed) {
  ScenarioConfig c = OfficeScenario(kind, 3.0 * 3600.0, seed);
  c.name = "office-3h";
  return c;
}

}  // namespace viwid::sim
