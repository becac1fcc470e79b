#include "viwid/estimator/pose_covariance.h"

#include <Eigen/Cholesky>

#include "viwid/estimator/pose.h"

namespace viwid::est {
Matrix6d TangentToBodyJacobian(const double* pose) {
  const Eigen::Matrix3d Rt = ToIsometry(pose).linear().transpose();
  Matrix6d J = Matrix6d::Zero();
  J.topLeftCorner<3, 3>() = Rt;
  J.bottomRightCorner<3, 3>() = 2.0 * Rt;  // half-angle tangent -> full angle
  return J;
}

Eigen::Matrix2d WorldXyCovariance(const Eigen::Isometry3d& map_T_body, const Matrix6d& body_cov) {
  const Eigen::Matrix3d R = map_T_body.linear();
  return (R * body_cov.topLeftCorner<3, 3>() * R.transpose()).topLeftCorner<2, 2>();
}

Eigen::Matrix3d TangentToWorldXyYawCovariance(const Matrix6d& tangent_cov) {
  Eigen::Matrix<double, 3, 6> T = Eigen::Matrix<double, 3, 6>::Zero();
  T(0, 0) = 1.0;
  T(1, 1) = 1.0;
  T(2, 5) = 2.0;
  return T * tangent_cov * T.transpose();
}

Matrix6d IncrementToBodyJacobian(const Eigen::Isometry3d& i_T_j) {
  Matrix6d J = Matrix6d::Identity();
  J.topLeftCorner<3, 3>() = i_T_j.linear().transpose();
  return J;
}

Matrix6d BodyPerturbationTransport(const Eigen::Isometry3d& k_T_t) {
  const Eigen::Matrix3d Rt = k_T_t.linear().transpose();
  Matrix6d A = Matrix6d::Zero();
  A.topLeftCorner<3, 3>() = Rt;
  A.topRightCorner<3, 3>() = -Rt * Skew(k_T_t.translation());
  A.bottomRightCorner<3, 3>() = Rt;
  return A;
}

std::optional<Matrix6d> UsableCovariance(const Matrix6d& m) {
  if (!m.allFinite()) return std::nullopt;
  const Matrix6d s = 0.5 * (m + m.transpose());
  if (Eigen::LLT<Matrix6d>(s).info() != Eigen::Success) return std::nullopt;
  return s;
}

std::optional<Matrix6d> PublishedPoseCovariance(const Matrix6d& keyframe_body_cov,
                                                const RelativeMotion& since_keyframe) {
  const Matrix6d A = BodyPerturbationTransport(since_keyframe.i_T_j);
  const Matrix6d J = IncrementToBodyJacobian(since_keyframe.i_T_j);
  return UsableCovariance(A * keyframe_body_cov * A.transpose() +
                          J * since_keyframe.covariance * J.transpose());
}

}  // namespace viwid::est
