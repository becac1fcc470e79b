// Smoother: AP initialization, dormancy (the persistent map) and AP output.
//
// Dormancy and double counting: an AP unseen for ap_dormant_after_s leaves
// the window. Its unary factors (height prior, initialization prior, map
// prior, fixed rays) and the marginalization prior are linearized together;
// the AP's marginal (mean, covariance) becomes its persistent-map entry and
// the AP is eliminated from the window prior (Schur complement). From then on
// the AP's own information lives only in the map entry: the unary factors are
// gone and the window prior no longer has an AP block. When the AP is seen
// again it re-enters with the map entry as its only prior. What is lost is
// the correlation between the AP and the poses at the time it left (the
// window prior keeps what the AP told those poses); the re-entering prior is
// the AP's exact marginal, not a second copy of the same bearings.
#include <ceres/covariance.h>
#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "viwid/estimator/factors/fixed_ray_factor.h"
#include "viwid/estimator/factors/marginal_prior_factor.h"
#include "viwid/estimator/factors/position_prior_factor.h"
#include "viwid/estimator/prior_blocks.h"
#include "viwid/estimator/smoother.h"

namespace viwid::est {

void Smoother::InitializeAp(ApTrack* ap, const Eigen::Vector2d& xy, double prior_sigma_m,
                            int64_t t_ns) {
  ap->x = {xy.x(), xy.y(), options_.ap_height_m};
  ap->state = ApState::kActive;
  ap->initialized_ns = t_ns;
  ap->mature = tuning_.maturity_sigma_m <= 0.0;
  ap->init_prior_xy = xy;
  ap->init_prior_sigma_m = tuning_.ap_xy_prior_sigma_m > 0.0 ? tuning_.ap_xy_prior_sigma_m
                                                             : std::max(prior_sigma_m, 0.0);
  const double s = ap->init_prior_sigma_m > 0.0 ? ap->init_prior_sigma_m : 5.0;
  ap->covariance =
      Eigen::Vector3d(s * s, s * s, std::pow(options_.ap_height_sigma_m, 2)).asDiagonal();
  ap->ray_sigma_m = s;
  ap_cov_valid_ = false;
}

TriangulationOptions Smoother::TriangulationOptionsFor(const ApTrack& ap) const {
  TriangulationOptions topt = tuning_.triangulation;
  topt.sigma_rad = options_.bearing_sigma_rad;
  topt.seed = tuning_.triangulation.seed + static_cast<uint64_t>(ap.index);  // per AP, reproducible
  return topt;
}

std::vector<Ray2> Smoother::CollectRays(const ApTrack& ap) const {
  std::vector<Ray2> rays;
  auto add_ray = [&](const Eigen::Isometry3d& wa, double z, bool ambiguous, int64_t t_ns) {
    if (model_.EndfireFactor(z, ambiguous) > 2.0) return;  // near end-fire: no use for a first guess
    Ray2 r;
    r.t_ns = t_ns;
    r.origin = wa.translation().head<2>();
    const double yaw = Yaw(wa.linear());
    r.azimuth_rad = WrapAngle(yaw + z - ap.bias);
    r.mirror_azimuth_rad = WrapAngle(yaw + M_PI - (z - ap.bias));
    r.array_yaw_rad = yaw;
    r.ambiguous = ambiguous;
    rays.push_back(r);
  };
  for (const FixedRay& f : ap.fixed_rays)
    add_ray(f.world_T_array, f.azimuth_rad, f.ambiguous, f.t_ns);
  for (const Keyframe& kf : window_.keyframes) {
    for (const RawBearing* b : model_.Representatives(kf, ap.index)) {
      add_ray(MeasurementModel::WorldTArray(kf, *b), b->azimuth_rad, b->ambiguous, b->t_ns);
    }
  }
  return rays;
}

void Smoother::RemoveApFromPrior(const ApTrack& ap) {
  const BlockKey ap_key{BlockKind::kAp, ap.index};
  const BlockKey bias_key{BlockKind::kBias, ap.index};
  if (window_.prior.Find(ap_key) < 0 && window_.prior.Find(bias_key) < 0) return;
  std::unique_ptr<ceres::CostFunction> cost(MarginalPriorFactor::Create(window_.prior));
  if (!cost) return;
  MarginalizationResult res =
      Marginalize({{cost.get(), nullptr, PriorBlocks(&window_, &aps_, tuning_.first_estimate_jacobians)}}, {ap_key, bias_key});
  if (res.ok) window_.prior = std::move(res.prior);
}

void Smoother::TryInitializeAps() {
  const int64_t now = window_.keyframes.back().t_ns;
  for (ApTrack& ap : aps_) {
    const bool initialize =
        ap.state == ApState::kBuffering && options_.ap_init == ApInitMethod::kTriangulation;
    const bool recheck = ap.state == ApState::kActive && !ap.mature && !ap.map_prior &&
                         tuning_.maturity_sigma_m > 0.0;
    if (!initialize && !recheck) continue;
    const double interval =
        initialize ? tuning_.triangulation_interval_s : tuning_.recheck_interval_s;
    if (now - ap.last_triangulation_ns < static_cast<int64_t>(1e9 * interval)) continue;
    ap.last_triangulation_ns = now;
    const std::vector<Ray2> rays = CollectRays(ap);
    if (static_cast<int>(rays.size()) < tuning_.triangulation.min_rays) continue;
    const TriangulationOptions topt = TriangulationOptionsFor(ap);
    const std::optional<TriangulationResult> res = TriangulateRays(rays, topt);
    if (!res) {
      // The rays no longer support the candidate: it was a ghost.
      if (ap.candidate &&
          now - ap.candidate_ns > static_cast<int64_t>(2e9 * tuning_.triangulation_confirm_s)) {
        ap.candidate.reset();
      }
      continue;
    }
    if (recheck) {
      // Only a clearly better, distant position is worth a jump.
      const Eigen::Vector2d current(ap.x[0], ap.x[1]);
      if ((res->position - current).norm() < tuning_.relocate_distance_m ||
          ScoreRays(rays, res->position, topt) >
              tuning_.relocate_score_ratio * ScoreRays(rays, current, topt)) {
        ap.candidate.reset();
        continue;
      }
    }
    if (!ap.candidate) {
      ap.candidate = res->position;
      ap.candidate_ns = now;
      continue;
    }
    if (now - ap.candidate_ns < static_cast<int64_t>(1e9 * tuning_.triangulation_confirm_s))
      continue;
    if ((res->position - *ap.candidate).norm() > tuning_.triangulation_confirm_distance_m) {
      ap.candidate = res->position;  // moved: start confirming the new one
      ap.candidate_ns = now;
      continue;
    }
    ap.candidate.reset();
    if (recheck) {
      RemoveApFromPrior(ap);
      ++stats_.aps_relocated;
    }
    InitializeAp(&ap, res->position, -1.0, now);
  }
}

void Smoother::UpdateDormancy(int64_t now_ns) {
  const int64_t dormant_ns = static_cast<int64_t>(options_.ap_dormant_after_s * 1e9);
  for (ApTrack& ap : aps_) {
    if (ap.state != ApState::kActive || now_ns - ap.last_seen_ns < dormant_ns) continue;
    bool in_window = false;
    for (const Keyframe& kf : window_.keyframes) {
      for (const RawBearing& b : kf.bearings) in_window = in_window || b.ap == ap.index;
    }
    if (in_window) continue;

    // The AP's unary factors plus the window prior, linearized together.
    std::vector<std::unique_ptr<ceres::CostFunction>> owned;
    std::vector<LinearizedFactor> factors;
    const BlockRef ap_block{{BlockKind::kAp, ap.index}, BlockType::kEuclidean, 3, ap.x.data()};
    auto add = [&](ceres::CostFunction* c, const ceres::LossFunction* loss,
                   std::vector<BlockRef> blocks) {
      owned.emplace_back(c);
      factors.push_back({c, loss, std::move(blocks)});
    };
    Eigen::Matrix3d Sz = Eigen::Matrix3d::Zero();
    Sz(2, 2) = 1.0 / options_.ap_height_sigma_m;
    add(PositionPriorFactor::Create(Eigen::Vector3d(0, 0, options_.ap_height_m), Sz), nullptr,
        {ap_block});
    if (ap.init_prior_sigma_m > 0.0) {
      Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
      S(0, 0) = S(1, 1) = 1.0 / ap.init_prior_sigma_m;
      add(PositionPriorFactor::Create(
              Eigen::Vector3d(ap.init_prior_xy.x(), ap.init_prior_xy.y(), 0), S),
          nullptr, {ap_block});
    }
    if (ap.map_prior) {
      add(PositionPriorFactor::Create(ap.map_prior->first,
                                      PositionPriorFactor::SqrtInformation(ap.map_prior->second)),
          nullptr, {ap_block});
    }
    const bool with_bias = options_.ap_bias_sigma_rad > 0.0;
    const BlockRef bias_block{{BlockKind::kBias, ap.index}, BlockType::kEuclidean, 1, &ap.bias};
    for (const FixedRay& r : ap.fixed_rays) {
      if (with_bias) {
        add(FixedRayFactor::CreateWithBias(r), loss_.get(), {ap_block, bias_block});
      } else {
        add(FixedRayFactor::Create(r), loss_.get(), {ap_block});
      }
    }
    if (with_bias) add(model_.BiasPrior(ap), nullptr, {bias_block});
    const int idx = window_.prior.Find(ap_block.key);
    const bool bias_in_prior = window_.prior.Find(bias_block.key) >= 0;
    std::vector<BlockKey> others;
    if (idx >= 0 || bias_in_prior) {
      for (const BlockKey& key : window_.prior.keys) {
        if (key != ap_block.key && key != bias_block.key) others.push_back(key);
      }
      if (ceres::CostFunction* c = MarginalPriorFactor::Create(window_.prior))
        add(c, nullptr, PriorBlocks(&window_, &aps_, tuning_.first_estimate_jacobians));
    }
    // The AP's (and its bias's) marginal: eliminate everything else. Kept
    // blocks are sorted by key: the AP (3), then the bias (1).
    MarginalizationResult marginal = Marginalize(factors, others);
    Eigen::Matrix3d cov = ap.covariance;
    if (marginal.ok && marginal.prior.A.rows() > 0) {
      const Eigen::MatrixXd info = marginal.prior.Information();
      cov = MarginalCovariance(info, 0, 3);
      if (with_bias && info.rows() == 4) {
        const double var = MarginalCovariance(info, 3, 1)(0, 0);
        if (std::isfinite(var) && var > 0.0) {
          // The bias goes with the map entry (its x–bias correlation is
          // dropped); the bias prior used until now is part of it.
          ap.bias_prior_mean = ap.bias;
          ap.bias_prior_sigma = std::min(std::sqrt(var), options_.ap_bias_sigma_rad);
        }
      }
    }
    if (idx >= 0 || bias_in_prior) {
      // The window prior without the AP and its bias (only the prior's own
      // information is kept there; the unary factors go to the map entry
      // alone).
      std::vector<LinearizedFactor> prior_only(factors.end() - 1, factors.end());
      MarginalizationResult without = Marginalize(prior_only, {ap_block.key, bias_block.key});
      if (without.ok) window_.prior = std::move(without.prior);
    }
    ap.map_prior = std::make_pair(Eigen::Vector3d(ap.x[0], ap.x[1], ap.x[2]), cov);
    ap.covariance = cov;
    ap.fixed_rays.clear();
    ap.init_prior_sigma_m = 0.0;
    ap.state = ApState::kDormant;
    ap_cov_valid_ = false;
  }
}

bool Smoother::WithWindowCovariance(
    const std::vector<const double*>& blocks,
    const std::function<void(const ceres::Covariance&)>& read) const {
  // ceres::Covariance only evaluates the problem; the const_cast lets it see
  // the parameter memory, nothing is modified.
  Smoother* self = const_cast<Smoother*>(this);
  return builder_.WithCovariance(&self->window_, &self->aps_, blocks, read);
}

void Smoother::ComputeApCovariances() const {
  if (ap_cov_valid_ || window_.keyframes.empty()) return;
  ap_cov_valid_ = true;
  std::vector<const double*> blocks;
  for (const ApTrack& ap : aps_) {
    if (ap.state == ApState::kActive) blocks.push_back(ap.x.data());
  }
  WithWindowCovariance(blocks, [&](const ceres::Covariance& covariance) {
    for (ApTrack& ap : const_cast<Smoother*>(this)->aps_) {
      if (ap.state != ApState::kActive) continue;
      double c[9];
      if (covariance.GetCovarianceBlock(ap.x.data(), ap.x.data(), c)) {
        ap.covariance = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c);
      }
    }
  });
}

std::vector<ApEstimate> Smoother::ApMap() const {
  ComputeApCovariances();
  std::vector<ApEstimate> out;
  out.reserve(aps_.size());
  for (const ApTrack& ap : aps_) {
    ApEstimate e;
    e.ap_id = ap.id;
    e.position = Eigen::Vector3d(ap.x[0], ap.x[1], ap.x[2]);
    e.covariance = ap.covariance;
    e.observations = ap.observations;
    e.bearings_gated = ap.bearings_gated;
    e.first_seen_ns = ap.first_seen_ns;
    e.last_seen_ns = ap.last_seen_ns;
    e.state = ap.state;
    out.push_back(e);
  }
  return out;
}

void Smoother::LoadApMap(const std::vector<ApEstimate>& aps) {
  for (const ApEstimate& e : aps) {
    if (e.ap_id.empty() || !e.position.allFinite() || !e.covariance.allFinite()) continue;
    InputResult reject = InputResult::kAccepted;
    const int idx = FindOrCreateAp(e.ap_id, e.first_seen_ns, &reject);
    if (idx < 0) continue;
    ApTrack& ap = aps_[idx];
    if (ap.state == ApState::kActive) continue;  // the live estimate wins
    ap.x = {e.position.x(), e.position.y(), e.position.z()};
    ap.covariance = 0.5 * (e.covariance + e.covariance.transpose());
    ap.map_prior = std::make_pair(e.position, ap.covariance);
    ap.state = ApState::kDormant;
    ap.observations = e.observations;
    ap.first_seen_ns = e.first_seen_ns;
    ap.last_seen_ns = e.last_seen_ns;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(ap.covariance.topLeftCorner<2, 2>());
    ap.ray_sigma_m = std::sqrt(std::max(es.eigenvalues()[1], 0.0));
    ap.mature = tuning_.maturity_sigma_m <= 0.0 || ap.ray_sigma_m <= tuning_.maturity_sigma_m;
  }
  ap_cov_valid_ = false;
}

}  // namespace viwid::est
