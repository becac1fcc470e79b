// Marginalization of the window's oldest keyframe (window_marginalization.h).
#include "viwid/estimator/window_marginalization.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "viwid/estimator/factors/bearing_factor.h"
#include "viwid/estimator/factors/marginal_prior_factor.h"
#include "viwid/estimator/factors/odometry_factor.h"
#include "viwid/estimator/factors/pose_prior_factor.h"
#include "viwid/estimator/fixed_ray_set.h"
#include "viwid/estimator/fixed_ray_sigma.h"
#include "viwid/estimator/pose_covariance.h"
#include "viwid/estimator/prior_blocks.h"

namespace viwid::est {

void WindowMarginalizer::ComputeLeavingPoseCovariances(Window* window, std::vector<ApTrack>* aps,
                                                       const WindowPolicy& policy,
                                                       const ProblemBuilder& builder) const {
  if (!tuning_.fixed_ray_sigma_from_marginal) return;
  // Only keyframes whose bearings will become fixed rays (to an AP not
  // mature) need it: once the APs are mapped this costs nothing.
  std::vector<Keyframe*> leaving;
  for (size_t i = 0; i < window->keyframes.size() && policy.WindowTooLong(window->keyframes, i);
       ++i) {
    Keyframe& kf = window->keyframes[i];
    for (const ApTrack& ap : *aps) {
      if ((ap.state != ApState::kActive || !ap.mature) &&
          !model_.Representatives(kf, ap.index).empty()) {
        leaving.push_back(&kf);
        break;
      }
    }
  }
  std::vector<const double*> blocks;
  for (const Keyframe* kf : leaving) blocks.push_back(kf->x.data());
  // On failure (rank deficient) nothing is set: the constants are used.
  builder.WithCovariance(window, aps, blocks, [&](const ceres::Covariance& covariance) {
    for (Keyframe* kf : leaving) {
      Eigen::Matrix<double, 6, 6, Eigen::RowMajor> c;
      if (covariance.GetCovarianceBlockInTangentSpace(kf->x.data(), kf->x.data(), c.data())) {
        kf->marginal_covariance = Matrix6d(c);
      }
    }
  });
}

double WindowMarginalizer::FixedRaySigma(const Keyframe& kf, const RawBearing& b,
                                         const Eigen::Isometry3d& wa, const ApTrack& ap) const {
  // The range the pose's position error is divided by: the AP's (≥ 1 m)
  // once it has an estimate, else a nominal 3 m along the measured ray.
  const bool located = ap.state == ApState::kActive;
  const Eigen::Vector3d x(ap.x[0], ap.x[1], ap.x[2]);
  const double range = (x - wa.translation()).head<2>().norm();
  const double rho = located ? std::max(range, 1.0) : 3.0;
  double pose_var = ConstantRayPoseVariance(tuning_.fixed_ray_position_sigma_m,
                                            tuning_.fixed_ray_yaw_sigma_rad, rho);
  if (kf.marginal_covariance) {
    const Eigen::Vector3d target =
        located && range >= 0.01
            ? Eigen::Vector3d(wa.translation() + (x - wa.translation()) * (rho / range))
            : Eigen::Vector3d(wa * Eigen::Vector3d(rho * std::cos(b.azimuth_rad),
                                                   rho * std::sin(b.azimuth_rad), 0.0));
    const std::optional<double> v = FixedRayPoseVariance(
        *pose_manifold_, kf.x.data(), *kf.marginal_covariance, b.k_T_array, target, b.ambiguous);
    // The constants stay the floor.
    if (v) pose_var = std::max(pose_var, tuning_.fixed_ray_marginal_scale * *v);
  }
  return std::sqrt(std::pow(model_.BearingSigma(b, wa, ap), 2) + pose_var);
}

Eigen::Matrix3d WindowMarginalizer::FrozenPoseCovariance(const Keyframe& kf) const {
  if (kf.covariance_when_newest) {
    const Eigen::Matrix3d c = TangentToWorldXyYawCovariance(*kf.covariance_when_newest);
    if (c.allFinite()) return c;
  }
  const double p = tuning_.fixed_ray_position_sigma_m;
  const double y = tuning_.fixed_ray_yaw_sigma_rad;
  return Eigen::Vector3d(p * p, p * p, y * y).asDiagonal();
}

bool WindowMarginalizer::MarginalizeOldest(Window* window, std::vector<ApTrack>* aps) {
  Keyframe& k0 = window->keyframes[0];
  Keyframe& k1 = window->keyframes[1];
  std::vector<std::unique_ptr<ceres::CostFunction>> owned;
  std::vector<LinearizedFactor> factors;
  auto pose_ref = [&](const Keyframe& kf) {
    return RefFor({BlockKind::kPose, kf.id}, window, aps);
  };
  auto ap_ref = [&](const ApTrack& ap) { return RefFor({BlockKind::kAp, ap.index}, window, aps); };
  auto bias_ref = [&](const ApTrack& ap) {
    return RefFor({BlockKind::kBias, ap.index}, window, aps);
  };
  auto add = [&](ceres::CostFunction* cost, const ceres::LossFunction* loss,
                 std::vector<BlockRef> blocks) {
    owned.emplace_back(cost);
    factors.push_back({cost, loss, std::move(blocks)});
  };

  if (ceres::CostFunction* c = MarginalPriorFactor::Create(window->prior))
    add(c, nullptr, PriorBlocks(window, aps, tuning_.first_estimate_jacobians));
  if (window->anchor_keyframe_id == k0.id) {
    add(PosePriorFactor::Create(window->anchor_pose, Matrix6d::Identity() / tuning_.anchor_sigma),
        nullptr, {pose_ref(k0)});
  }
  add(OdometryFactor::Create(k1.prev_T_this, k1.sqrt_info), nullptr, {pose_ref(k0), pose_ref(k1)});
  if (ceres::CostFunction* v = model_.VerticalPrior(k0)) add(v, nullptr, {pose_ref(k0)});

  const size_t first_bearing = factors.size();
  bool bearings_kept = true;
  const bool with_bias = options_.ap_bias_sigma_rad > 0.0;

  std::vector<MarginalizedBearing> log;
  for (ApTrack& ap : *aps) {
    for (const RawBearing* b : model_.Representatives(k0, ap.index)) {
      const Eigen::Isometry3d wa = MeasurementModel::WorldTArray(k0, *b);
      MarginalizedBearing entry;
      entry.t_ns = b->t_ns;
      entry.ap_id = ap.id;
      const Eigen::Vector3d x(ap.x[0], ap.x[1], ap.x[2]);
      if (ap.state == ApState::kActive && ap.mature) {
        if (MeasurementModel::TooCloseForABearing(ap, wa)) continue;
        const double r = BearingResidual(wa, x, b->azimuth_rad - ap.bias, b->ambiguous);
        const double sigma = model_.BearingSigma(*b, wa, ap);
        // Recorded before the inlier test: an outlier's place is a repeat too.
        const double repeat = ap.prior_places.InflationAndRecord(wa.translation().head<2>(),
                                                                 b->t_ns, tuning_.prior_places);
        entry.whitened_residual = r / sigma;
        if (std::abs(entry.whitened_residual) > tuning_.prior_inlier_sigmas) {
          log.push_back(entry);  // outlier: dropped, weight 0
          continue;
        }
        BearingConstants c{b->k_T_array, b->azimuth_rad, repeat * sigma, b->ambiguous};
        if (with_bias) {
          add(BearingFactor::CreateWithBias(c), loss_, {pose_ref(k0), ap_ref(ap), bias_ref(ap)});
        } else {
          add(BearingFactor::Create(c), loss_, {pose_ref(k0), ap_ref(ap)});
        }
        log.push_back(entry);
      } else {
        // Immature or not yet initialized: the pose's last estimate becomes fixed.
        FixedRay ray;
        ray.t_ns = b->t_ns;
        ray.world_T_array = wa;
        ray.azimuth_rad = b->azimuth_rad;
        ray.sigma_rad = FixedRaySigma(k0, *b, wa, ap);
        ray.ambiguous = b->ambiguous;
        ray.pose_cov = FrozenPoseCovariance(k0);
        AddFixedRay(&ap.fixed_rays, ray, tuning_.fixed_ray_min_spacing_m,
                    ap.mature ? tuning_.max_fixed_rays_mature : tuning_.max_fixed_rays_per_ap);
        entry.fixed_ray = true;
        log.push_back(entry);
      }
    }
  }

  MarginalizationResult res = Marginalize(factors, {BlockKey{BlockKind::kPose, k0.id}});
  if (!res.ok) {
    // Retry without the bearings (a non-finite bearing Jacobian); the gauge
    // and the odometry chain must survive.
    factors.resize(first_bearing);
    log.clear();
    res = Marginalize(factors, {BlockKey{BlockKind::kPose, k0.id}});
    bearings_kept = false;
  }
  if (res.ok) {
    window->prior = std::move(res.prior);
    // Weights of the bearings that entered the prior, in factor order.
    size_t w = first_bearing;
    for (MarginalizedBearing& e : log) {
      if (!e.fixed_ray && std::abs(e.whitened_residual) <= tuning_.prior_inlier_sigmas) {
        e.weight = w < res.factor_weights.size() ? res.factor_weights[w] : 0.0;
        ++w;
      }
    }
  } else {
    LOG(WARNING) << "marginalization failed; re-anchoring at the next pose";
    window->prior = MarginalPrior();
    window->anchor_keyframe_id = k1.id;
    window->anchor_pose = ToIsometry(k1.x);
  }
  if (window->anchor_keyframe_id == k0.id)
    window->anchor_keyframe_id = -1;  // carried in the prior now
  if (tuning_.log_marginalized_bearings) log_.insert(log_.end(), log.begin(), log.end());
  if (tuning_.log_marginalized_poses) poses_.emplace_back(k0.t_ns, ToIsometry(k0.x));
  window->keyframes.pop_front();
  return bearings_kept;
}

}  // namespace viwid::est
