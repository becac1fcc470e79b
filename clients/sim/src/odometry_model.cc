// Odometry drift models. The covariance attached to each sample is the
// variance of the random part of the increment plus the systematic part
// (scale, biases) counted as if it decorrelated every
// systematic_correlation_s: per step (e·dt)² · (τ/dt), which over any
// interval T ≤ τ is at least the true systematic error (e·T)².
#include "viwid/sim/odometry_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "viwid/sim/rng.h"

namespace viwid::sim {
namespace {

constexpr double kTransFloorM = 1e-4;  // σ floors keep the covariance positive definite
constexpr double kRotFloorRad = 1e-5;

double YawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

Eigen::Matrix3d Rz(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

struct Increment {
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 1> variance = Eigen::Matrix<double, 6, 1>::Zero();
};

Increment VioIncrement(const Eigen::Isometry3d& truth, double dt, const VioOdometrySpec& s,
                       double inflate, Rng& rng) {
  Increment inc;
  const Eigen::Vector3d t = truth.translation();
  const double ds = t.norm();
  const double yaw_err = s.yaw_rate_bias_rad_per_s * dt +
                         s.yaw_random_walk_rad_per_sqrt_s * std::sqrt(dt) * rng.Normal();
  const double sq = std::sqrt(ds);
  const Eigen::Vector3d noise(s.translation_random_walk_m_per_sqrt_m * sq * rng.Normal(),
                              s.translation_random_walk_m_per_sqrt_m * sq * rng.Normal(),
                              s.z_random_walk_m_per_sqrt_m * sq * rng.Normal());
  inc.delta.linear() = truth.linear() * Rz(yaw_err);
  inc.delta.translation() = (1.0 + s.scale_error) * t + noise;
  const double tr_rw =
      s.translation_random_walk_m_per_sqrt_m * s.translation_random_walk_m_per_sqrt_m * ds;
  for (int i = 0; i < 2; ++i) {
    const double sys = s.scale_error * t[i];
    inc.variance[i] = tr_rw + sys * sys * inflate;
  }
  const double sys_z = s.scale_error * t.z();
  inc.variance[2] =
      s.z_random_walk_m_per_sqrt_m * s.z_random_walk_m_per_sqrt_m * ds + sys_z * sys_z * inflate;
  inc.variance[3] = inc.variance[4] = 0.0;
  const double bias = s.yaw_rate_bias_rad_per_s * dt;
  inc.variance[5] = s.yaw_random_walk_rad_per_sqrt_s * s.yaw_random_walk_rad_per_sqrt_s * dt +
                    bias * bias * inflate;
  return inc;
}

// Differential drive: the truth increment is an arc of length Δs turning Δψ;
// the measured one is rebuilt from the corrupted (Δs, Δψ) with the midpoint
// heading: (Δs cos(Δψ/2), Δs sin(Δψ/2)).
Increment WheelIncrement(const Eigen::Isometry3d& truth, const WheelOdometrySpec& s, double inflate,
                         Rng& rng) {
  Increment inc;
  const Eigen::Vector3d t = truth.translation();
  const double dpsi = YawOf(truth.linear());
  const double ds = (t.x() >= 0 ? 1.0 : -1.0) * t.head<2>().norm();
  const double abs_ds = std::abs(ds), abs_dpsi = std::abs(dpsi);
  const double ds_m = (1.0 + s.scale_error) * ds +
                      s.translation_noise_per_sqrt_m * std::sqrt(abs_ds) * rng.Normal();
  const double dpsi_m = (1.0 + s.wheelbase_error) * dpsi + s.yaw_error_per_m * ds +
                        s.yaw_noise_per_sqrt_m * std::sqrt(abs_ds) * rng.Normal() +
                        s.yaw_noise_per_sqrt_rad * std::sqrt(abs_dpsi) * rng.Normal();
  inc.delta.linear() = Rz(dpsi_m);
  inc.delta.translation() =
      Eigen::Vector3d(ds_m * std::cos(0.5 * dpsi_m), ds_m * std::sin(0.5 * dpsi_m), 0.0);
  const double sys_s = s.scale_error * ds;
  const double sys_psi = s.wheelbase_error * dpsi + s.yaw_error_per_m * ds;
  const double var_psi = s.yaw_noise_per_sqrt_m * s.yaw_noise_per_sqrt_m * abs_ds +
                         s.yaw_noise_per_sqrt_rad * s.yaw_noise_per_sqrt_rad * abs_dpsi +
                         sys_psi * sys_psi * inflate;
  inc.variance[0] = s.translation_noise_per_sqrt_m * s.translation_noise_per_sqrt_m * abs_ds +
                    sys_s * sys_s * inflate;
  inc.variance[1] = 0.25 * ds * ds * var_psi;  // lateral from the midpoint heading
  inc.variance[5] = var_psi;
  return inc;
}

}  // namespace

std::vector<OdometrySample> SimulateOdometry(const std::vector<TruthPose>& truth,
                                             const OdometrySpec& spec, uint64_t seed) {
  std::vector<OdometrySample> out;
  if (truth.empty()) return out;
  if (!(spec.systematic_correlation_s >= 0)) {
    throw std::invalid_argument("odometry: systematic_correlation_s must be >= 0");
  }
  Rng rng(seed);
  out.reserve(truth.size());
  OdometrySample first;
  first.t_ns = truth[0].t_ns;
  first.odom_T_body = truth[0].world_T_body;
  out.push_back(first);
  Eigen::Isometry3d pose = truth[0].world_T_body;
  for (size_t k = 1; k < truth.size(); ++k) {
    const double dt = static_cast<double>(truth[k].t_ns - truth[k - 1].t_ns) * 1e-9;
    if (!(dt > 0)) throw std::invalid_argument("odometry: truth timestamps must increase");
    const Eigen::Isometry3d delta = truth[k - 1].world_T_body.inverse() * truth[k].world_T_body;
    const double inflate = spec.systematic_correlation_s / dt;
    Increment inc;
    switch (spec.kind) {
      case OdometryKind::kPerfect:
        inc.delta = delta;
        break;
      case OdometryKind::kVioLike:
        inc = VioIncrement(delta, dt, spec.vio, inflate, rng);
        break;
      case OdometryKind::kWheelLike:
        inc = WheelIncrement(delta, spec.wheel, inflate, rng);
        break;
    }
    pose = pose * inc.delta;
    // Re-orthonormalize now and then: thousands of products drift off SO(3).
    if (k % 1000 == 0) {
      pose.linear() = Eigen::Quaterniond(pose.linear()).normalized().toRotationMatrix();
    }
    OdometrySample s;
    s.t_ns = truth[k].t_ns;
    s.odom_T_body = pose;
    if (spec.emit_covariance) {
      Matrix6d cov = Matrix6d::Zero();
      for (int i = 0; i < 3; ++i) cov(i, i) = inc.variance[i] + kTransFloorM * kTransFloorM;
      for (int i = 3; i < 6; ++i) cov(i, i) = inc.variance[i] + kRotFloorRad * kRotFloorRad;
      s.increment_covariance = cov;
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace viwid::sim
