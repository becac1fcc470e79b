#include "viwid/estimator/pose.h"

#include <cmath>

#include <ceres/product_manifold.h>

namespace viwid::est {

PoseBlock ToPoseBlock(const Eigen::Isometry3d& T) {
  PoseBlock p;
  const Eigen::Quaterniond q(T.rotation());
  p[0] = T.translation().x();
  p[1] = T.translation().y();
  p[2] = T.translation().z();
  p[3] = q.x();
  p[4] = q.y();
  p[5] = q.z();
  p[6] = q.w();
  return p;
}

Eigen::Isometry3d ToIsometry(const double* pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Quaterniond q(pose[6], pose[3], pose[4], pose[5]);
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(pose[0], pose[1], pose[2]);
  return T;
}

std::unique_ptr<ceres::Manifold> MakePoseManifold() {
  return std::make_unique<
      ceres::ProductManifold<ceres::EuclideanManifold<3>, ceres::EigenQuaternionManifold>>();
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

double Yaw(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

double WrapAngle(double a) {
  if (!std::isfinite(a)) return a;
  if (a > 3.0 * M_PI || a < -3.0 * M_PI) a = std::remainder(a, 2.0 * M_PI);  // rare: far off
  while (a > M_PI) a -= 2.0 * M_PI;
  while (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

Vector6d PoseMinus(const double* y, const double* x) {
  Vector6d d;
  d.head<3>() = Eigen::Vector3d(y[0] - x[0], y[1] - x[1], y[2] - x[2]);
  const Eigen::Quaterniond qy(y[6], y[3], y[4], y[5]);
  const Eigen::Quaterniond qx(x[6], x[3], x[4], x[5]);
  d.tail<3>() = QuaternionMinus(qy, qx);
  return d;
}

}  // namespace viwid::est
