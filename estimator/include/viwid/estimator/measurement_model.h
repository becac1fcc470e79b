// How the window's measurements are modelled, the same for every part that
// uses them (fuse's SensorModel plays this role): a bearing's σ (inflated
// towards end-fire for a linear array's front-back-ambiguous bearings), the
// one representative per AP per keyframe that stands for its bearings, where
// the array was when a bearing was taken, and the two unary priors (an AP's
// bias, a keyframe's vertical). The problem builder, the marginalization and
// the AP life cycle must all see a bearing the same way, so they share this
// and none of them owns it.
#pragma once

#include <ceres/cost_function.h>

#include <vector>

#include "viwid/estimator/options.h"
#include "viwid/estimator/tuning.h"
#include "viwid/estimator/window_state.h"

namespace viwid::est {

class MeasurementModel {
 public:
  // `options` and `tuning` must outlive the model (the Smoother's copies).
  MeasurementModel(const EstimatorOptions& options, const EstimatorTuning& tuning)
      : options_(options), tuning_(tuning) {}

  // world <- array at the bearing's time, from keyframe kf's estimate.
  static Eigen::Isometry3d WorldTArray(const Keyframe& kf, const RawBearing& b);
  // Whether an array at world_T_array is too close to the AP (within 0.2 m
  // horizontally) for a bearing factor: under the AP the azimuth is
  // undefined and its Jacobian grows as 1/range. Such a factor, a fixed ray
  // above all, pins the AP: when the AP's other data put it behind the ray's
  // origin, the ray's residual is zero only on its half-line, whose point
  // nearest the AP is the origin, so the solve pulls the AP onto it (seen on
  // the simulator: an AP 1e-7 m from a ray's origin for 170 s, its
  // information ~1e14, and the published pose without covariance for 21% of
  // the run). Every part that adds a bearing or a ray to a problem (the
  // window, the marginalization, dormancy) leaves such factors out, judged
  // at the AP's estimate when the problem is built.
  static bool TooCloseForABearing(const ApTrack& ap, const Eigen::Isometry3d& world_T_array);
  // σ of a bearing: its own (or the configured) σ, inflated towards
  // end-fire for ambiguous (linear-array) bearings.
  double BearingSigma(const RawBearing& b, const Eigen::Isometry3d& world_T_array,
                      const ApTrack& ap) const;
  // The σ factor at azimuth_rad (1 for a bearing that is not ambiguous).
  double EndfireFactor(double azimuth_rad, bool ambiguous) const;
  // The bearings of keyframe kf that stand for AP ap in the problem: all of
  // them, or with options.thin_bearings_per_keyframe their circular medoid.
  // Cached in the keyframe until a bearing is added.
  std::vector<const RawBearing*> Representatives(const Keyframe& kf, int ap) const;
  // The bias's prior as a factor (mean and σ from the ApTrack or the options).
  ceres::CostFunction* BiasPrior(const ApTrack& ap) const;
  // The keyframe's vertical prior (factors/vertical_factor.h); nullptr with
  // options.vertical kFree.
  ceres::CostFunction* VerticalPrior(const Keyframe& kf) const;

 private:
  const EstimatorOptions& options_;
  const EstimatorTuning& tuning_;
};

}  // namespace viwid::est
