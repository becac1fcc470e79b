// The window's measurement model (measurement_model.h).
#include "viwid/estimator/measurement_model.h"

#include <ceres/normal_prior.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "viwid/estimator/bearing_thinning.h"
#include "viwid/estimator/factors/bearing_factor.h"
#include "viwid/estimator/factors/vertical_factor.h"

namespace viwid::est {

Eigen::Isometry3d MeasurementModel::WorldTArray(const Keyframe& kf, const RawBearing& b) {
  return ToIsometry(kf.x) * b.k_T_array;
}

bool MeasurementModel::TooCloseForABearing(const ApTrack& ap,
                                           const Eigen::Isometry3d& world_T_array) {
  constexpr double kMinHorizontalRangeM = 0.2;
  return (Eigen::Vector2d(ap.x[0], ap.x[1]) - world_T_array.translation().head<2>()).norm() <
         kMinHorizontalRangeM;
}

double MeasurementModel::EndfireFactor(double azimuth_rad, bool ambiguous) const {
  if (!ambiguous) return 1.0;
  // Angle from broadside of the front-folded direction.
  const double a = std::abs(std::asin(std::clamp(std::sin(azimuth_rad), -1.0, 1.0)));
  if (a <= tuning_.endfire_start_rad) return 1.0;
  const double x = (a - tuning_.endfire_start_rad) / (0.5 * M_PI - tuning_.endfire_start_rad);
  return 1.0 + tuning_.endfire_gain * x * x;
}

double MeasurementModel::BearingSigma(const RawBearing& b, const Eigen::Isometry3d& world_T_array,
                                      const ApTrack& ap) const {
  if (!b.ambiguous) return b.sigma_rad;
  double f = EndfireFactor(b.azimuth_rad, true);
  if (ap.state == ApState::kActive) {
    const Eigen::Vector3d x(ap.x[0], ap.x[1], ap.x[2]);
    f = std::max(f, EndfireFactor(PredictBearing(world_T_array, x, true), true));
  }
  return b.sigma_rad * f;
}

std::vector<const RawBearing*> MeasurementModel::Representatives(const Keyframe& kf, int ap) const {
  if (!kf.representatives_valid) {
    kf.representatives.clear();
    std::map<int, std::vector<int>> by_ap;
    for (size_t i = 0; i < kf.bearings.size(); ++i)
      by_ap[kf.bearings[i].ap].push_back(static_cast<int>(i));
    for (auto& [a, idx] : by_ap) {
      if (!options_.thin_bearings_per_keyframe || idx.size() <= 1) {
        kf.representatives[a] = idx;
        continue;
      }
      // Compare directions in the keyframe's frame (azimuth + the yaw of the
      // array relative to the keyframe body), so rotation within the
      // interval does not spread the samples.
      std::vector<double> angles;
      angles.reserve(idx.size());
      for (int i : idx)
        angles.push_back(kf.bearings[i].azimuth_rad + Yaw(kf.bearings[i].k_T_array.linear()));
      kf.representatives[a] = {idx[CircularMedoid(angles)]};
    }
    kf.representatives_valid = true;
  }
  std::vector<const RawBearing*> out;
  auto it = kf.representatives.find(ap);
  if (it == kf.representatives.end()) return out;
  for (int i : it->second) out.push_back(&kf.bearings[i]);
  return out;
}

ceres::CostFunction* MeasurementModel::BiasPrior(const ApTrack& ap) const {
  ceres::Matrix A(1, 1);
  A(0, 0) = 1.0 / (ap.bias_prior_sigma > 0.0 ? ap.bias_prior_sigma : options_.ap_bias_sigma_rad);
  ceres::Vector b(1);
  b(0) = ap.bias_prior_mean;
  return new ceres::NormalPrior(A, b);
}

ceres::CostFunction* MeasurementModel::VerticalPrior(const Keyframe& kf) const {
  switch (options_.vertical) {
    case VerticalModel::kFollowOdometry:
      return VerticalFactor::Create(kf.odom_T_body, tuning_.vertical_z_sigma_m,
                                    tuning_.vertical_tilt_sigma_rad);
    case VerticalModel::kGround:
    case VerticalModel::kGravityOnly:
      return VerticalFactor::Create(kf.odom_T_body, 0.0, tuning_.vertical_tilt_sigma_rad);
    case VerticalModel::kFree:
      break;
  }
  return nullptr;
}

}  // namespace viwid::est
