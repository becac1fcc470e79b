#include "viwid/estimator/factors/vertical_factor.h"

#include <ceres/autodiff_cost_function.h>

namespace viwid::est {
namespace {

struct VerticalFunctor {
  VerticalFunctor(const Eigen::Isometry3d& odom_T_body, double sigma_z, double sigma_tilt)
      : z_odom(odom_T_body.translation().z()),
        up_odom(odom_T_body.linear().transpose() * Eigen::Vector3d::UnitZ()),
        inv_sigma_z(sigma_z > 0.0 ? 1.0 / sigma_z : 0.0),
        inv_sigma_tilt(1.0 / sigma_tilt) {}

  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
    // R(q)ᵀ e_z without normalizing: Ceres keeps q on the unit sphere.
    const Eigen::Matrix<T, 3, 1> up = q.conjugate() * Eigen::Matrix<T, 3, 1>(T(0), T(0), T(1));
    residual[0] = (pose[2] - T(z_odom)) * T(inv_sigma_z);
    for (int i = 0; i < 3; ++i) residual[1 + i] = (up[i] - T(up_odom[i])) * T(inv_sigma_tilt);
    return true;
  }

  double z_odom;
  Eigen::Vector3d up_odom;
  double inv_sigma_z, inv_sigma_tilt;
};

}  // namespace

ceres::CostFunction* VerticalFactor::Create(const Eigen::Isometry3d& odom_T_body,
                                            double sigma_z_m, double sigma_tilt_rad) {
  return new ceres::AutoDiffCostFunction<VerticalFunctor, 4, 7>(
      new VerticalFunctor(odom_T_body, sigma_z_m, sigma_tilt_rad));
}

}  // namespace viwid::est
