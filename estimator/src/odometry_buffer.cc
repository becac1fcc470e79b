#include "viwid/estimator/odometry_buffer.h"

#include <algorithm>
#include <cmath>

namespace viwid::est {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

double RotationAngle(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(R).angle();
}

}  // namespace

void ComposeCovariance(const Eigen::Isometry3d& i_T_k, const Eigen::Isometry3d& k_T_j,
                       const Matrix6d& cov_ik, const Matrix6d& cov_kj, Matrix6d* cov_ij) {
  const Eigen::Matrix3d R_ik = i_T_k.linear();
  const Eigen::Matrix3d R_kj = k_T_j.linear();
  Matrix6d F = Matrix6d::Identity();
  F.block<3, 3>(0, 3) = -R_ik * Skew(k_T_j.translation());
  F.block<3, 3>(3, 3) = R_kj.transpose();
  Matrix6d G = Matrix6d::Identity();
  G.block<3, 3>(0, 0) = R_ik;
  *cov_ij = F * cov_ik * F.transpose() + G * cov_kj * G.transpose();
}

std::optional<Eigen::Isometry3d> OdometryBuffer::PoseAt(int64_t t_ns) const {
  if (samples_.empty() || t_ns < samples_.front().t_ns || t_ns > samples_.back().t_ns) {
    return std::nullopt;
  }
  auto it = std::lower_bound(samples_.begin(), samples_.end(), t_ns,
                             [](const OdometrySample& s, int64_t t) { return s.t_ns < t; });
  if (it->t_ns == t_ns) return it->odom_T_body;
  const OdometrySample& b = *it;
  const OdometrySample& a = *(it - 1);
  const double f = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  const Eigen::Quaterniond qa(a.odom_T_body.rotation());
  const Eigen::Quaterniond qb(b.odom_T_body.rotation());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = qa.slerp(f, qb).toRotationMatrix();
  T.translation() = (1.0 - f) * a.odom_T_body.translation() + f * b.odom_T_body.translation();
  return T;
}

std::optional<RelativeMotion> OdometryBuffer::Compose(int64_t t_a, int64_t t_b,
                                                      const EstimatorOptions& o) const {
  auto cmp = [](const OdometrySample& s, int64_t t) { return s.t_ns < t; };
  auto ia = std::lower_bound(samples_.begin(), samples_.end(), t_a, cmp);
  auto ib = std::lower_bound(samples_.begin(), samples_.end(), t_b, cmp);
  if (ia == samples_.end() || ib == samples_.end() || ia->t_ns != t_a || ib->t_ns != t_b ||
      ib < ia) {
    return std::nullopt;
  }
  RelativeMotion m;
  m.i_T_j = ia->odom_T_body.inverse() * ib->odom_T_body;
  bool any_covariance = false;
  for (auto it = ia + 1; it <= ib; ++it) {
    const Eigen::Isometry3d step = (it - 1)->odom_T_body.inverse() * it->odom_T_body;
    m.path_length_m += step.translation().norm();
    m.rotation_rad += RotationAngle(step.linear());
    any_covariance = any_covariance || it->increment_covariance.has_value();
  }
  const double D = m.path_length_m;
  const double A = m.rotation_rad;
  const double var_t = o.odom_sigma_trans_floor_m * o.odom_sigma_trans_floor_m +
                       std::pow(o.odom_sigma_trans_per_m * D, 2);
  const double var_r = o.odom_sigma_rot_floor_rad * o.odom_sigma_rot_floor_rad +
                       std::pow(o.odom_sigma_rot_per_rad * A, 2) +
                       std::pow(o.odom_sigma_rot_per_m * D, 2);
  if (!any_covariance) {
    m.covariance.setZero();
    m.covariance.diagonal() << var_t, var_t, var_t, var_r, var_r, var_r;
    return m;
  }
  // Propagate the per-sample covariances; a sample without one gets the
  // configured sigmas of its own motion (no floor: the floor is per interval).
  Matrix6d cov = Matrix6d::Zero();
  Eigen::Isometry3d acc = Eigen::Isometry3d::Identity();
  for (auto it = ia + 1; it <= ib; ++it) {
    const Eigen::Isometry3d step = (it - 1)->odom_T_body.inverse() * it->odom_T_body;
    Matrix6d step_cov;
    if (it->increment_covariance && it->increment_covariance->allFinite()) {
      step_cov = *it->increment_covariance;
    } else {
      const double d = step.translation().norm();
      const double a = RotationAngle(step.linear());
      const double vt = std::pow(o.odom_sigma_trans_per_m * d, 2);
      const double vr = std::pow(o.odom_sigma_rot_per_rad * a, 2) +
                        std::pow(o.odom_sigma_rot_per_m * d, 2);
      step_cov.setZero();
      step_cov.diagonal() << vt, vt, vt, vr, vr, vr;
    }
    Matrix6d next;
    ComposeCovariance(acc, step, cov, step_cov, &next);
    cov = next;
    acc = acc * step;
  }
  // Floors keep the information bounded for a robot standing still.
  for (int k = 0; k < 3; ++k) {
    cov(k, k) += o.odom_sigma_trans_floor_m * o.odom_sigma_trans_floor_m;
    cov(k + 3, k + 3) += o.odom_sigma_rot_floor_rad * o.odom_sigma_rot_floor_rad;
  }
  m.covariance = 0.5 * (cov + cov.transpose());
  return m;
}

void OdometryBuffer::TrimBefore(int64_t t_ns) {
  while (samples_.size() > 1 && samples_[1].t_ns <= t_ns) samples_.pop_front();
}

}  // namespace viwid::est
