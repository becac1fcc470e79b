#include "viwid/estimator/factors/pose_prior_factor.h"

#include <ceres/autodiff_cost_function.h>

namespace viwid::est {
namespace {

struct PosePriorFunctor {
  PosePriorFunctor(const Eigen::Isometry3d& mean, const Matrix6d& sqrt_information)
      : t_mean(mean.translation()),
        q_mean(Eigen::Quaterniond(mean.rotation()).normalized()),
        sqrt_info(sqrt_information) {}

  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Vec3> t(pose);
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
    Eigen::Quaternion<T> d = q_mean.conjugate().cast<T>() * q;
    if (d.w() < T(0)) d.coeffs() = -d.coeffs();
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = t - t_mean.cast<T>();
    e.template tail<3>() = T(2.0) * d.vec();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = sqrt_info.cast<T>() * e;
    return true;
  }

  Eigen::Vector3d t_mean;
  Eigen::Quaterniond q_mean;
  Matrix6d sqrt_info;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

}  // namespace

ceres::CostFunction* PosePriorFactor::Create(const Eigen::Isometry3d& mean,
                                             const Matrix6d& sqrt_information) {
  return new ceres::AutoDiffCostFunction<PosePriorFunctor, 6, 7>(
      new PosePriorFunctor(mean, sqrt_information));
}

}  // namespace viwid::est
