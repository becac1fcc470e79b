// Pose parameter blocks and the manifold arithmetic shared by the factors and
// the marginalization.
//
// A pose block is 7 doubles [tx, ty, tz, qx, qy, qz, qw] (world <- body), the
// memory layout of Eigen's Quaternion coefficients, on the manifold
// ceres::ProductManifold<EuclideanManifold<3>, EigenQuaternionManifold>.
// Tangent: [δt (3), δφ (3)]. Ceres 2.1's EigenQuaternionManifold perturbs on
// the LEFT with a HALF-angle tangent: Plus(q, δφ) = Exp(δφ) ⊗ q with
// Exp(δφ) = [sin|δφ| δφ/|δφ|, cos|δφ|], i.e. a rotation by 2|δφ|. Its Minus
// does not canonicalize the quaternion sign, so QuaternionMinus below does
// (q and −q are the same rotation; a prior must not see a 2π jump).
#pragma once

#include <array>
#include <memory>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/jet.h>
#include <ceres/manifold.h>

namespace viwid::est {

using PoseBlock = std::array<double, 7>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

PoseBlock ToPoseBlock(const Eigen::Isometry3d& T);
Eigen::Isometry3d ToIsometry(const double* pose);
inline Eigen::Isometry3d ToIsometry(const PoseBlock& p) { return ToIsometry(p.data()); }

// The manifold of a pose block (owned by the caller; Ceres problems are given
// their own instances).
std::unique_ptr<ceres::Manifold> MakePoseManifold();

// [v]×: Skew(v)·w = v × w.
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);

// Yaw of a rotation (rotation about world z of the body x axis).
double Yaw(const Eigen::Matrix3d& R);
// Wraps an angle to (−π, π].
double WrapAngle(double a);

// Minus on the quaternion manifold with the sign canonicalized:
// Log(y ⊗ x⁻¹) with the half-angle convention of EigenQuaternionManifold,
// choosing the representative of y ⊗ x⁻¹ with w ≥ 0. Scale-invariant in y,
// so it is also well defined (and differentiable) off the unit sphere.
template <typename T>
Eigen::Matrix<T, 3, 1> QuaternionMinus(const Eigen::Quaternion<T>& y,
                                       const Eigen::Quaterniond& x) {
  using std::atan2;
  using std::sqrt;
  Eigen::Quaternion<T> d = y * x.conjugate().cast<T>();
  if (d.w() < T(0)) d.coeffs() = -d.coeffs();
  const T vnorm2 = d.vec().squaredNorm();
  if (vnorm2 > T(1e-300)) {
    const T vnorm = sqrt(vnorm2);
    return d.vec() * (atan2(vnorm, d.w()) / vnorm);
  }
  // Near the identity: atan2(|v|, w)/|v| -> 1/w.
  return d.vec() / d.w();
}

// Minus on the pose manifold: [t_y − t_x ; QuaternionMinus(q_y, q_x)].
Vector6d PoseMinus(const double* y, const double* x);

}  // namespace viwid::est
