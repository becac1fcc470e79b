// Pose prior: the first-pose anchor that fixes the gauge (world frame =
// odometry frame at the first pose, DESIGN §3).
//
// Residual (6): r = S · [t − t̄ ; 2·vec(q̄⁻¹ ⊗ q)] with the relative quaternion's
// sign canonicalized (w ≥ 0); S the square-root information (6×6).
// Once the anchored pose is marginalized the anchor is carried inside the
// marginalization prior (then fixed-lag equals batch on a linear problem).
#pragma once

#include <ceres/cost_function.h>

#include "viwid/estimator/types.h"

namespace viwid::est {

class PosePriorFactor {
 public:
  // Parameter blocks: pose (7).
  static ceres::CostFunction* Create(const Eigen::Isometry3d& mean,
                                     const Matrix6d& sqrt_information);
};

}  // namespace viwid::est
