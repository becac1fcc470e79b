// RSSI of an AP at the robot (docs/simulator.md §rssi):
//   rssi = p0 − 10 n log10(d) − walls · wall_loss − [nlos] extra_loss
//          + s(x, y) + fading
// s is a stationary Gaussian random field per AP over the robot's floor
// position (random Fourier features of a squared-exponential covariance with
// the given σ and correlation length), so the same place gives similar
// values; fading is white per update.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "viwid/sim/scenario.h"

namespace viwid::sim {

class ShadowingField {
 public:
  ShadowingField() = default;
  ShadowingField(double sigma_db, double length_m, uint64_t seed, int num_waves = 64);
  double At(const Eigen::Vector2d& p) const;

 private:
  double amplitude_ = 0.0;
  std::vector<Eigen::Vector2d> k_;
  std::vector<double> phase_;
};

// Mean RSSI (no shadowing, no fading) at 3D distance d with `walls` walls.
double MeanRssiDbm(const RssiSpec& spec, double distance_m, int walls, bool nlos,
                   double nlos_extra_loss_db);

}  // namespace viwid::sim
