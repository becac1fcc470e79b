#include "viwid/estimator/factors/odometry_factor.h"

#include <Eigen/Eigenvalues>
#include <ceres/autodiff_cost_function.h>

namespace viwid::est {
namespace {

struct OdometryFunctor {
  OdometryFunctor(const Eigen::Isometry3d& i_T_j, const Matrix6d& sqrt_information)
      : dt(i_T_j.translation()),
        dq(Eigen::Quaterniond(i_T_j.rotation()).normalized()),
        sqrt_info(sqrt_information) {}

  template <typename T>
  bool operator()(const T* pose_i, const T* pose_j, T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Vec3> t_i(pose_i);
    const Eigen::Map<const Vec3> t_j(pose_j);
    const Eigen::Map<const Eigen::Quaternion<T>> q_i(pose_i + 3);
    const Eigen::Map<const Eigen::Quaternion<T>> q_j(pose_j + 3);
    const Eigen::Quaternion<T> q_i_inv = q_i.conjugate();
    Eigen::Quaternion<T> d = dq.conjugate().cast<T>() * q_i_inv * q_j;
    if (d.w() < T(0)) d.coeffs() = -d.coeffs();
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = q_i_inv * (t_j - t_i) - dt.cast<T>();
    e.template tail<3>() = T(2.0) * d.vec();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = sqrt_info.cast<T>() * e;
    return true;
  }

  Eigen::Vector3d dt;
  Eigen::Quaterniond dq;
  Matrix6d sqrt_info;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

}  // namespace

ceres::CostFunction* OdometryFactor::Create(const Eigen::Isometry3d& i_T_j,
                                            const Matrix6d& sqrt_information) {
  return new ceres::AutoDiffCostFunction<OdometryFunctor, 6, 7, 7>(
      new OdometryFunctor(i_T_j, sqrt_information));
}

Matrix6d SqrtInformation(const Matrix6d& covariance, double min_variance) {
  const Matrix6d sym = 0.5 * (covariance + covariance.transpose());
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(sym);
  Eigen::Matrix<double, 6, 1> inv_sqrt;
  for (int k = 0; k < 6; ++k) {
    inv_sqrt[k] = 1.0 / std::sqrt(std::max(es.eigenvalues()[k], min_variance));
  }
  return es.eigenvectors() * inv_sqrt.asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace viwid::est
