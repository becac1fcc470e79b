// Bearing factor: a WiFi bearing to an AP at the measurement's own time.
//
// Parameters: the keyframe pose k (world <- body at t_k, 7), the AP position
// x (world, 3) and optionally the AP's bias b (1).
// Constants: k_T_array = (odom_T_k⁻¹ · odom_T_body(t)) · body_T_array — the
// odometry increment from the keyframe to the bearing's time composed with
// the array mounting — so the array's world pose is
//   world_T_array = world_T_k · k_T_array,
//   R_wa = R_k R_ka,  t_wa = t_k + R_k t_ka.
// Residual (1): r = AzimuthResidual(h(R_wa, t_wa, x), z − b, ambiguous) / σ with
// h and the max-mixture of bearing_model.h. The robust loss and the gate are
// applied by the caller (the loss through ceres, the gate before insertion).
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Geometry>

namespace viwid::est {

struct BearingConstants {
  Eigen::Isometry3d k_T_array = Eigen::Isometry3d::Identity();
  double azimuth_rad = 0.0;
  double sigma_rad = 0.07;
  bool ambiguous = false;
};

class BearingFactor {
 public:
  // Parameter blocks: pose (7), ap (3).
  static ceres::CostFunction* Create(const BearingConstants& c);
  // Parameter blocks: pose (7), ap (3), bias (1).
  static ceres::CostFunction* CreateWithBias(const BearingConstants& c);
};

// The same prediction in plain doubles (gating, inlier tests, initialization):
// the azimuth, or with ambiguous (a linear array) the cone angle.
double PredictBearing(const Eigen::Isometry3d& world_T_array, const Eigen::Vector3d& ap,
                      bool ambiguous = false);
// Whitened-free residual in radians, max-mixture when ambiguous.
double BearingResidual(const Eigen::Isometry3d& world_T_array, const Eigen::Vector3d& ap,
                       double azimuth_rad, bool ambiguous);

}  // namespace viwid::est
