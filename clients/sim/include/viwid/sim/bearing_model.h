// The per-AP bearing-error process (docs/simulator.md §bearings).
//
//   error_k = bias + c_k + [bad: o_k + w_k] + [linear: d_k]
//   c_k = ρ c_{k-1} + sqrt(1 − ρ²) σ n_k            (AR(1) core)
//   good -> bad with hazard factor_k / good_mean_s  (factor: NLOS, walls)
//   bad duration ~ min(LogNormal(median, σ_log), max)
//   o_k: magnitude m ~ LogNormal (or, rarely, uniform "wild" in [90°, 180°]),
//        random sign; or towards a reflection: β · (image azimuth − true
//        azimuth) of the wall whose offset is nearest m, β = m / |offset|
//        clamped to [0.3, 1], following the geometry; plus a random walk.
//   w_k: white noise inside bad stretches.
//   linear: the report is the reference (the cone angle, ConeAngleInArray:
//   FoldFront(θ) compressed towards broadside by the AP's elevation) plus
//   the error; beyond the start angle (of θ_f = FoldFront(θ), the angle the
//   error statistics of DESIGN §6 are binned by) an extra error towards
//   broadside d_k = −sign(θ_f) σ_d(θ_f) |z_k| (z AR(1)), reported value folded
//   into the front half; mirror runs (mirror-prone APs only) report π − value.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "viwid/sim/rng.h"
#include "viwid/sim/scenario.h"

namespace viwid::sim {

class BearingErrorProcess {
 public:
  // mirror_prone: this AP's linear-array bearings may report π − θ.
  BearingErrorProcess(const BearingErrorSpec& spec, ArrayKind kind, double bias_rad,
                      bool mirror_prone, uint64_t seed);

  // Advances the good/bad state to time t_s (seconds, increasing). factor
  // multiplies the good->bad hazard. Returns the wall index whose reflection
  // the current bad stretch follows, or -1 (then no geometry is needed).
  // reflection_offsets(): (wall index, wrapped image azimuth − true azimuth)
  // of the walls that give a specular reflection now; called only when a new
  // stretch wants to follow one.
  template <typename ReflectionsFn>
  int Advance(double t_s, double factor, const ReflectionsFn& reflection_offsets) {
    AdvanceState(t_s, factor);
    if (bad_ && wall_ == kPickWall) PickWall(reflection_offsets());
    return bad_ ? wall_ : -1;
  }

  struct Output {
    double reported = 0.0;  // (−π, π]
    double error = 0.0;     // reported − reference, wrapped
    bool bad = false;
    bool mirrored = false;
  };
  // reference: what an error-free array reports (SimulatedBearing::
  // reference_rad: the true azimuth, or a linear array's cone angle).
  // reflection_offset: wrapped (image azimuth − true azimuth) of the followed
  // wall, when Advance returned one and it still reflects; else NaN.
  Output Emit(double true_azimuth, double reference, double reflection_offset);

  bool in_bad() const { return bad_; }

 private:
  static constexpr int kPickWall = -2;
  void AdvanceState(double t_s, double factor);
  void PickWall(const std::vector<std::pair<int, double>>& reflections);

  BearingErrorSpec spec_;
  ArrayKind kind_;
  double bias_;
  bool mirror_prone_;
  Rng rng_;
  // The linear array's own draws (end-fire AR(1), mirror runs): rng_ then
  // draws the same bias/core/bad-stretch sequence for either array kind, so
  // square vs linear on one seed is a paired comparison.
  Rng linear_rng_;
  bool started_ = false;
  double t_ = 0.0, dt_ = 0.0;
  double core_ = 0.0;
  bool bad_ = false;
  double bad_end_ = 0.0;
  int wall_ = -1;
  double beta_ = 1.0;
  double magnitude_ = 0.0;  // drawn |offset| of the current stretch
  double offset_ = 0.0;     // current bad offset
  double drift_ = 0.0;      // random walk on top of it
  double lin_z_ = 0.0;      // AR(1) unit state of the end-fire error
  double mirror_end_ = -1.0;
};

}  // namespace viwid::sim
