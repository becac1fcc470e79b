// Buffer of odometry samples: interpolated poses at bearing times and the
// composition of the samples between two keyframes into one relative
// measurement with its covariance.
//
// Covariance convention (types.h): per increment, (δt, δφ) with δt in the
// previous body frame and δφ the right-perturbation rotation error, matching
// OdometryFactor's residual. Composing i→k with k→j
// (t_ij = t_ik + R_ik t_kj, R_ij = R_ik R_kj) to first order:
//   δt_ij = δt_ik − R_ik [t_kj]× δφ_ik + R_ik δt_kj
//   δφ_ij = R_kjᵀ δφ_ik + δφ_kj
//   Σ_ij = F Σ_ik Fᵀ + G Σ_kj Gᵀ,  F = [I, −R_ik[t_kj]×; 0, R_kjᵀ],  G = [R_ik, 0; 0, I].
// When no sample of the interval carries a covariance, the configured sigmas
// apply to the interval as a whole (odometry drift is systematic, so σ grows
// with the distance and angle of the interval, not with √samples):
//   σ_t = hypot(floor_t, k_t·D),  σ_φ = √(floor_φ² + (k_φ·A)² + (k_φm·D)²),
// D the path length and A the rotation angle summed over the interval.
#pragma once

#include <deque>
#include <optional>

#include "viwid/estimator/options.h"
#include "viwid/estimator/types.h"

namespace viwid::est {

struct RelativeMotion {
  Eigen::Isometry3d i_T_j = Eigen::Isometry3d::Identity();
  Matrix6d covariance = Matrix6d::Identity();
  double path_length_m = 0.0;
  double rotation_rad = 0.0;
};

// Compose's arithmetic one sample at a time (O(1) per sample): the relative
// motion from a start sample to the last one added, with the same covariance
// rule (the configured sigmas over the interval when no sample carries a
// covariance, else per-sample propagation plus the floors). Compose runs
// through one of these, so both give the same bits for the same samples. The
// smoother keeps one from its reference keyframe to the newest sample for the
// published pose's covariance.
class IncrementComposer {
 public:
  IncrementComposer(const OdometrySample& start, const EstimatorOptions& options);
  // s must be later than the last sample added (not checked).
  void Add(const OdometrySample& s);
  int64_t start_ns() const { return start_ns_; }
  int64_t last_ns() const { return last_ns_; }
  RelativeMotion Result() const;

 private:
  // The noise model's coefficients (EstimatorOptions::odom_sigma_*).
  double trans_per_m_, rot_per_rad_, rot_per_m_, trans_floor_m_, rot_floor_rad_;
  int64_t start_ns_ = 0;
  int64_t last_ns_ = 0;
  Eigen::Isometry3d odom_T_start_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d odom_T_last_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d start_T_last_ = Eigen::Isometry3d::Identity();  // product of the steps
  Matrix6d covariance_ = Matrix6d::Zero();  // per-sample propagation, no floors
  double path_length_m_ = 0.0;
  double rotation_rad_ = 0.0;
  bool any_covariance_ = false;
};

class OdometryBuffer {
 public:
  void Add(const OdometrySample& s) { samples_.push_back(s); }
  bool empty() const { return samples_.empty(); }
  size_t size() const { return samples_.size(); }
  const OdometrySample& newest() const { return samples_.back(); }
  const OdometrySample& oldest() const { return samples_.front(); }

  // odom_T_body at t (linear/slerp interpolation); nullopt outside the buffer.
  std::optional<Eigen::Isometry3d> PoseAt(int64_t t_ns) const;
  // Relative motion between the samples at t_a and t_b (both must be sample
  // times in the buffer, t_a ≤ t_b).
  std::optional<RelativeMotion> Compose(int64_t t_a, int64_t t_b,
                                        const EstimatorOptions& options) const;
  // Drops samples older than t_ns, keeping the last one at or before it.
  void TrimBefore(int64_t t_ns);
  void Clear() { samples_.clear(); }

 private:
  std::deque<OdometrySample> samples_;
};

// Covariance composition step (see above).
void ComposeCovariance(const Eigen::Isometry3d& i_T_k, const Eigen::Isometry3d& k_T_j,
                       const Matrix6d& cov_ik, const Matrix6d& cov_kj, Matrix6d* cov_ij);

}  // namespace viwid::est
