// Per-AP bearing-error process: bias + AR(1) core + semi-Markov bad stretches
// (+ linear-array end-fire degradation and mirrored reports). The form and the
// calibration are documented in docs/simulator.md; the header has the math.
#include "viwid/sim/bearing_model.h"

#include <algorithm>
#include <cmath>

namespace viwid::sim {

BearingErrorProcess::BearingErrorProcess(const BearingErrorSpec& spec, ArrayKind kind,
                                         double bias_rad, bool mirror_prone, uint64_t seed)
    : spec_(spec),
      kind_(kind),
      bias_(bias_rad),
      mirror_prone_(mirror_prone),
      rng_(seed),
      linear_rng_(MixSeed(seed, 1)) {
  // Start the AR(1) states in their stationary distributions.
  core_ = rng_.Normal(spec_.core_sigma_rad);
  lin_z_ = rng_.Normal();
}

void BearingErrorProcess::AdvanceState(double t_s, double factor) {
  const double nominal_dt = 2.0 / (spec_.update_rate_min_hz + spec_.update_rate_max_hz);
  dt_ = started_ ? std::max(0.0, t_s - t_) : nominal_dt;
  t_ = t_s;
  started_ = true;
  const double rho = std::clamp(spec_.core_rho, 0.0, 1.0);
  core_ = rho * core_ + std::sqrt(1.0 - rho * rho) * rng_.Normal(spec_.core_sigma_rad);
  if (bad_ && t_s >= bad_end_) {
    // A stretch ends with at least one good update, so stretches stay apart.
    bad_ = false;
    wall_ = -1;
  } else if (!bad_) {
    const double hazard = spec_.good_mean_s > 0 ? std::max(0.0, factor) / spec_.good_mean_s : 0.0;
    if (rng_.Bernoulli(1.0 - std::exp(-hazard * dt_))) {
      bad_ = true;
      const double duration =
          std::min(rng_.LogNormal(spec_.bad_median_s, spec_.bad_log_sigma), spec_.bad_max_s);
      bad_end_ = t_s + duration;
      drift_ = 0.0;
      const double magnitude =
          rng_.Bernoulli(spec_.bad_wild_fraction)
              ? rng_.Uniform(spec_.bad_wild_min_rad, spec_.bad_wild_max_rad)
              : rng_.LogNormal(spec_.bad_offset_median_rad, spec_.bad_offset_log_sigma);
      magnitude_ = std::min(magnitude, M_PI);
      // The random offset is also the fallback of a reflection stretch whose
      // wall stops reflecting (or when none reflects).
      offset_ = rng_.Sign() * magnitude_;
      wall_ = rng_.Bernoulli(spec_.reflection_fraction) ? kPickWall : -1;
    }
  } else {
    drift_ += spec_.bad_drift_rad_per_sqrt_s * std::sqrt(dt_) * rng_.Normal();
  }
  if (kind_ == ArrayKind::kLinear) {
    const double r = std::clamp(spec_.linear_degrade_rho, 0.0, 1.0);
    lin_z_ = r * lin_z_ + std::sqrt(1.0 - r * r) * linear_rng_.Normal();
  }
}

void BearingErrorProcess::PickWall(const std::vector<std::pair<int, double>>& reflections) {
  wall_ = -1;
  double best = 0.0;
  for (const auto& [wall, off] : reflections) {
    const double miss = std::abs(std::abs(off) - magnitude_);
    if (wall_ < 0 || miss < best) {
      wall_ = wall;
      best = miss;
      beta_ = std::clamp(magnitude_ / std::max(std::abs(off), 1e-6), 0.3, 1.0);
    }
  }
}

BearingErrorProcess::Output BearingErrorProcess::Emit(double true_azimuth, double reference,
                                                      double reflection_offset) {
  Output out;
  double e = bias_ + core_;
  if (bad_) {
    if (wall_ >= 0 && std::isfinite(reflection_offset)) offset_ = beta_ * reflection_offset;
    e += offset_ + drift_ + rng_.Normal(spec_.bad_noise_rad);
    out.bad = true;
  }
  if (kind_ == ArrayKind::kSquare) {
    out.reported = WrapAngle(reference + e);
    out.error = WrapAngle(out.reported - reference);
    return out;
  }
  // Linear array: only the (cone) angle from broadside is measurable.
  const double theta_f = FoldFront(true_azimuth);
  const double off = std::abs(theta_f);
  const double half_pi = 0.5 * M_PI;
  if (off > spec_.linear_degrade_start_rad && spec_.linear_degrade_start_rad < half_pi) {
    const double x =
        (off - spec_.linear_degrade_start_rad) / (half_pi - spec_.linear_degrade_start_rad);
    const double sigma =
        spec_.linear_degrade_max_sigma_rad * std::pow(x, spec_.linear_degrade_power);
    e += -(theta_f >= 0 ? 1.0 : -1.0) * sigma * std::abs(lin_z_);
  }
  const double v = FoldFront(reference + e);
  if (mirror_prone_ && off > spec_.linear_mirror_start_rad) {
    if (t_ >= mirror_end_ && linear_rng_.Bernoulli(spec_.linear_mirror_probability)) {
      mirror_end_ = t_ + linear_rng_.Exponential(spec_.linear_mirror_mean_s);
    }
    out.mirrored = t_ < mirror_end_;
  } else {
    mirror_end_ = -1.0;
  }
  out.reported = out.mirrored ? WrapAngle(M_PI - v) : v;
  out.error = WrapAngle(out.reported - reference);
  return out;
}

}  // namespace viwid::sim
