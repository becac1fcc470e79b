#include "viwid/estimator/odometry_buffer.h"

#include <algorithm>
#include <cmath>

#include "viwid/estimator/pose.h"

namespace viwid::est {
namespace {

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

IncrementComposer::IncrementComposer(const OdometrySample& start, const EstimatorOptions& o)
    : trans_per_m_(o.odom_sigma_trans_per_m),
      rot_per_rad_(o.odom_sigma_rot_per_rad),
      rot_per_m_(o.odom_sigma_rot_per_m),
      trans_floor_m_(o.odom_sigma_trans_floor_m),
      rot_floor_rad_(o.odom_sigma_rot_floor_rad),
      start_ns_(start.t_ns),
      last_ns_(start.t_ns),
      odom_T_start_(start.odom_T_body),
      odom_T_last_(start.odom_T_body) {}

void IncrementComposer::Add(const OdometrySample& s) {
  const Eigen::Isometry3d step = odom_T_last_.inverse() * s.odom_T_body;
  const double d = step.translation().norm();
  const double a = RotationAngle(step.linear());
  path_length_m_ += d;
  rotation_rad_ += a;
  any_covariance_ = any_covariance_ || s.increment_covariance.has_value();
  // Per-sample propagation, used when any sample of the interval carries a
  // covariance (kept up to date always: a later sample may). A sample
  // without one gets the configured sigmas of its own motion (no floor: the
  // floor is per interval).
  Matrix6d step_cov;
  if (s.increment_covariance && s.increment_covariance->allFinite()) {
    step_cov = *s.increment_covariance;
  } else {
    const double vt = std::pow(trans_per_m_ * d, 2);
    const double vr = std::pow(rot_per_rad_ * a, 2) + std::pow(rot_per_m_ * d, 2);
    step_cov.setZero();
    step_cov.diagonal() << vt, vt, vt, vr, vr, vr;
  }
  Matrix6d next;
  ComposeCovariance(start_T_last_, step, covariance_, step_cov, &next);
  covariance_ = next;
  start_T_last_ = start_T_last_ * step;
  last_ns_ = s.t_ns;
  odom_T_last_ = s.odom_T_body;
}

RelativeMotion IncrementComposer::Result() const {
  RelativeMotion m;
  m.i_T_j = odom_T_start_.inverse() * odom_T_last_;
  m.path_length_m = path_length_m_;
  m.rotation_rad = rotation_rad_;
  const double D = path_length_m_;
  const double A = rotation_rad_;
  if (!any_covariance_) {
    // Drift is systematic: σ grows with the interval's distance and angle.
    const double var_t = trans_floor_m_ * trans_floor_m_ + std::pow(trans_per_m_ * D, 2);
    const double var_r = rot_floor_rad_ * rot_floor_rad_ + std::pow(rot_per_rad_ * A, 2) +
                         std::pow(rot_per_m_ * D, 2);
    m.covariance.setZero();
    m.covariance.diagonal() << var_t, var_t, var_t, var_r, var_r, var_r;
    return m;
  }
  // Floors keep the information bounded for a robot standing still.
  Matrix6d cov = covariance_;
  for (int k = 0; k < 3; ++k) {
    cov(k, k) += trans_floor_m_ * trans_floor_m_;
    cov(k + 3, k + 3) += rot_floor_rad_ * rot_floor_rad_;
  }
  m.covariance = 0.5 * (cov + cov.transpose());
  return m;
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
  IncrementComposer c(*ia, o);
  for (auto it = ia + 1; it <= ib; ++it) c.Add(*it);
  return c.Result();
}

void OdometryBuffer::TrimBefore(int64_t t_ns) {
  while (samples_.size() > 1 && samples_[1].t_ns <= t_ns) samples_.pop_front();
}

}  // namespace viwid::est
