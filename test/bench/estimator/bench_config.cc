#include "bench_config.h"

#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>

#include "sim_runner.h"

namespace viwid::est::bench {
namespace {

using Setter = std::function<void(Config*, double)>;

const std::map<std::string, Setter>& Setters() {
  static const std::map<std::string, Setter> setters = {
      {"sigma", [](Config* c, double v) { c->options.bearing_sigma_rad = v; }},
      {"huber",
       [](Config* c, double v) {
         c->options.loss = RobustLoss::kHuber;
         c->options.loss_scale = v;
       }},
      {"cauchy",
       [](Config* c, double v) {
         c->options.loss = RobustLoss::kCauchy;
         c->options.loss_scale = v;
       }},
      {"gate", [](Config* c, double v) { c->options.gate_rad = v; }},
      {"bias", [](Config* c, double v) { c->options.ap_bias_sigma_rad = v; }},
      {"window", [](Config* c, double v) { c->options.window_s = v; }},
      {"dormant", [](Config* c, double v) { c->options.ap_dormant_after_s = v; }},
      {"thin", [](Config* c, double v) { c->options.thin_bearings_per_keyframe = v > 0.0; }},
      {"iters", [](Config* c, double v) { c->options.max_iterations = static_cast<uint32_t>(v); }},
      {"time", [](Config* c, double v) { c->options.max_solve_time_s = v; }},
      {"kfint", [](Config* c, double v) { c->options.keyframe_interval_s = v; }},
      {"rssi",
       [](Config* c, double v) {
         c->options.ap_init = v > 0.0 ? ApInitMethod::kRssiPeak : ApInitMethod::kTriangulation;
       }},
      {"mat", [](Config* c, double v) { c->tuning.maturity_sigma_m = v; }},
      {"matinl", [](Config* c, double v) { c->tuning.maturity_min_inlier_share = v; }},
      {"matage", [](Config* c, double v) { c->tuning.maturity_min_age_s = v; }},
      {"matobs",
       [](Config* c, double v) { c->tuning.maturity_min_observations = static_cast<int>(v); }},
      {"demote", [](Config* c, double v) { c->tuning.demote_below_inlier_share = v; }},
      {"matamb", [](Config* c, double v) { c->tuning.maturity_sigma_ambiguous_m = v; }},
      {"matef", [](Config* c, double v) { c->tuning.maturity_max_endfire_factor = v; }},
      {"altdist", [](Config* c, double v) { c->tuning.triangulation.alternative_distance_m = v; }},
      {"altmargin", [](Config* c, double v) { c->tuning.triangulation.ambiguous_min_margin = v; }},
      {"holdpose",
       [](Config* c, double v) { c->tuning.immature_ambiguous_rays_hold_pose = v > 0.0; }},
      {"inl", [](Config* c, double v) { c->tuning.prior_inlier_sigmas = v; }},
      {"placer", [](Config* c, double v) { c->tuning.prior_places.radius_m = v; }},
      {"placemem", [](Config* c, double v) { c->tuning.prior_places.memory_s = v; }},
      {"rayinf", [](Config* c, double v) { c->tuning.ray_sigma_inflation = v; }},
      {"maxrays",
       [](Config* c, double v) { c->tuning.max_fixed_rays_per_ap = static_cast<int>(v); }},
      {"maxrays_mature",
       [](Config* c, double v) { c->tuning.max_fixed_rays_mature = static_cast<int>(v); }},
      {"rayposs", [](Config* c, double v) { c->tuning.fixed_ray_position_sigma_m = v; }},
      {"rayyaws", [](Config* c, double v) { c->tuning.fixed_ray_yaw_sigma_rad = v; }},
      {"raymarg", [](Config* c, double v) { c->tuning.fixed_ray_sigma_from_marginal = v > 0.0; }},
      {"raymargscale", [](Config* c, double v) { c->tuning.fixed_ray_marginal_scale = v; }},
      {"rayspacing", [](Config* c, double v) { c->tuning.fixed_ray_min_spacing_m = v; }},
      {"relocate", [](Config* c, double v) { c->tuning.relocate_distance_m = v; }},
      {"confirm", [](Config* c, double v) { c->tuning.triangulation_confirm_s = v; }},
      {"tmaxsig", [](Config* c, double v) { c->tuning.triangulation.max_sigma_m = v; }},
      {"tspread", [](Config* c, double v) { c->tuning.triangulation.min_spread_rad = v; }},
      {"tinl", [](Config* c, double v) { c->tuning.triangulation.inlier_rad = v; }},
      {"tmin",
       [](Config* c, double v) { c->tuning.triangulation.min_inliers = static_cast<int>(v); }},
      {"tblocks",
       [](Config* c, double v) { c->tuning.triangulation.min_time_blocks = static_cast<int>(v); }},
      {"efgain", [](Config* c, double v) { c->tuning.endfire_gain = v; }},
      {"efstart", [](Config* c, double v) { c->tuning.endfire_start_rad = v; }},
      {"eflim", [](Config* c, double v) { c->tuning.triangulation.endfire_limit_rad = v; }},
      {"fej", [](Config* c, double v) { c->tuning.first_estimate_jacobians = v > 0.0; }},
      {"dense", [](Config* c, double v) { c->tuning.sparse_linear_solver = v <= 0.0; }},
      {"apprior", [](Config* c, double v) { c->tuning.ap_xy_prior_sigma_m = v; }},
      {"rssi_sigma", [](Config* c, double v) { c->tuning.rssi_init_sigma_m = v; }},
  };
  return setters;
}

}  // namespace

Config MakeConfig(const std::string& name, const sim::SimulatedRun& run,
                  const EstimatorOptions* base) {
  Config c;
  c.name = name;
  c.options = base ? *base : testing::OptionsFor(run);
  if (name == "viwid") {
  } else if (name == "huber") {
    c.options.loss = RobustLoss::kHuber;
    c.options.loss_scale = 1.345;
  } else if (name == "rssi") {
    c.options.ap_init = ApInitMethod::kRssiPeak;
  } else if (name == "batch") {
    c.options.batch = true;
    c.batch = true;
  } else if (name == "causal") {
    // Nothing marginalized, scored online: a causal full-history reference
    // with the same factors (after 200 keyframes it solves every
    // batch_solve_every_keyframes). Its gap to "viwid" is what the fixed lag
    // costs; its gap to "batch" is what causality costs.
    c.options.batch = true;
  } else if (name == "nobias") {
    c.options.ap_bias_sigma_rad = 0.0;
  } else if (name == "nothin") {
    c.options.thin_bearings_per_keyframe = false;
  } else if (name == "authors") {
    // The paper's GTSAM configuration as re-run in DESIGN §6: σ 32°, Huber
    // 1.345, RSSI-peak initialization with a 1 m AP prior, every bearing,
    // no gate, no maturity, 60 s fixed lag.
    c.options.bearing_sigma_rad = 32.0 * M_PI / 180.0;
    c.options.loss = RobustLoss::kHuber;
    c.options.loss_scale = 1.345;
    c.options.ap_init = ApInitMethod::kRssiPeak;
    c.options.window_s = 60.0;
    c.options.gate_rad = M_PI;
    c.options.thin_bearings_per_keyframe = false;
    c.options.ap_bias_sigma_rad = 0.0;
    c.tuning.ap_xy_prior_sigma_m = 1.0;
    c.tuning.maturity_sigma_m = 0.0;
    c.tuning.prior_inlier_sigmas = 1e9;
  } else {
    throw std::invalid_argument("unknown configuration '" + name + "'");
  }
  return c;
}

void ApplyOverrides(const std::string& overrides, Config* config) {
  std::stringstream ss(overrides);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("override '" + item + "' is not key=value");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    auto it = Setters().find(key);
    if (it == Setters().end()) throw std::invalid_argument("unknown override key '" + key + "'");
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(v)) {
      throw std::invalid_argument("override '" + item + "' has no numeric value");
    }
    it->second(config, v);
  }
}

std::string OverrideKeys() {
  std::string out;
  for (const auto& [k, s] : Setters()) out += "  " + k + "\n";
  return out;
}

}  // namespace viwid::est::bench
