// Vertical prior: a keyframe's height and tilt (roll, pitch) follow the
// odometry's own (DESIGN §5, "What the odometry knows that bearings do not").
//
// Azimuth-only bearings observe neither z nor roll/pitch. VIO/LIO roll and
// pitch are drift-free (gravity), and a ground robot's z, roll and pitch are
// fixed by its floor, so the odometry's absolute values are the best
// estimate there is; without this, only the relative odometry factors hold
// them and the solver tilts the array to explain biased bearings (the
// published pose leaves the floor). With world = odom at the first pose
// (both z axes along gravity), the correction map←odom then has no roll or
// pitch (and no z with the height term). VerticalModel::kGround uses the
// tilt term alone and holds the height through the odometry factors, whose
// motion along the body z it replaces by 0 (smoother.cc, CreateKeyframe).
//
// Residual (4): r = [ (t_z − z_odom) / σ_z ;  (R(q)ᵀ e_z − R_odomᵀ e_z) / σ_tilt ]
// — the height difference and the difference of the world's up direction
// seen in the body frame (3 components, rank 2: |·| ≈ the tilt angle
// between the two attitudes for small angles; yaw does not enter). σ_z ≤ 0
// leaves the height out (residual 0): gravity only.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Geometry>

namespace viwid::est {

class VerticalFactor {
 public:
  // Parameter blocks: pose (7). odom_T_body: the odometry's pose at the
  // keyframe.
  static ceres::CostFunction* Create(const Eigen::Isometry3d& odom_T_body, double sigma_z_m,
                                     double sigma_tilt_rad);
};

}  // namespace viwid::est
