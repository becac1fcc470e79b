// RSSI: log-distance path loss, wall and NLOS losses, a spatially correlated
// shadowing field and white fading.
#include "viwid/sim/rssi_model.h"

#include <algorithm>
#include <cmath>

#include "viwid/sim/rng.h"

namespace viwid::sim {

// Random Fourier features: for k ~ N(0, I/ℓ²) and φ ~ U(0, 2π),
// f(p) = σ sqrt(2/N) Σ cos(k_i·p + φ_i) has covariance
// σ² exp(−|Δp|²/(2ℓ²)) (Rahimi & Recht), and is nearly Gaussian for large N.
ShadowingField::ShadowingField(double sigma_db, double length_m, uint64_t seed, int num_waves) {
  if (!(sigma_db > 0) || !(length_m > 0) || num_waves <= 0) return;
  Rng rng(seed);
  amplitude_ = sigma_db * std::sqrt(2.0 / num_waves);
  for (int i = 0; i < num_waves; ++i) {
    k_.emplace_back(rng.Normal() / length_m, rng.Normal() / length_m);
    phase_.push_back(rng.Uniform(0.0, 2.0 * M_PI));
  }
}

double ShadowingField::At(const Eigen::Vector2d& p) const {
  double s = 0.0;
  for (size_t i = 0; i < k_.size(); ++i) s += std::cos(k_[i].dot(p) + phase_[i]);
  return amplitude_ * s;
}

double MeanRssiDbm(const RssiSpec& spec, double distance_m, int walls, bool nlos,
                   double nlos_extra_loss_db) {
  const double d = std::max(distance_m, 0.5);
  return spec.p0_dbm - 10.0 * spec.path_loss_exponent * std::log10(d) - walls * spec.wall_loss_db -
         (nlos ? nlos_extra_loss_db : 0.0);
}

}  // namespace viwid::sim
