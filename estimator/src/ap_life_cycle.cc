// The AP life cycle (ap_life_cycle.h): the table, initialization,
// maturity, relocation, dormancy and the persistent map. Eviction is in
// ap_eviction.cc.
#include "viwid/estimator/ap_life_cycle.h"

#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "viwid/estimator/ap_eviction.h"
#include "viwid/estimator/factors/bearing_factor.h"
#include "viwid/estimator/factors/fixed_ray_factor.h"
#include "viwid/estimator/factors/marginal_prior_factor.h"
#include "viwid/estimator/factors/position_prior_factor.h"
#include "viwid/estimator/fixed_ray_set.h"
#include "viwid/estimator/prior_blocks.h"

namespace viwid::est {

uint32_t ApLifeCycle::NumActive() const {
  uint32_t active = 0;
  for (const ApTrack& ap : aps_) active += ap.state == ApState::kActive ? 1 : 0;
  return active;
}

int ApLifeCycle::FindOrCreate(const std::string& id, int64_t t_ns, Window* window,
                              InputResult* reject, bool* evicted) {
  auto it = ap_index_.find(id);
  if (it != ap_index_.end()) return it->second;
  int index = static_cast<int>(aps_.size());
  if (aps_.size() >= options_.max_aps) {
    // Full: a buffering entry gives way (ap_eviction.h), else refused.
    index = PickApToEvict(aps_);
    if (index < 0) {
      *reject = InputResult::kRejectedTooManyAps;
      return -1;
    }
    Evict(index, window);
    *evicted = true;
  }
  ApTrack ap;
  ap.id = id;
  ap.index = index;
  ap.first_seen_ns = t_ns;
  ap.last_seen_ns = t_ns;
  if (index == static_cast<int>(aps_.size())) {
    aps_.push_back(std::move(ap));
  } else {
    aps_[index] = std::move(ap);
  }
  ap_index_[id] = index;
  return index;
}

bool ApLifeCycle::InitializesFromRssi(const ApTrack& ap) const {
  return ap.state == ApState::kBuffering && options_.ap_init == ApInitMethod::kRssiPeak;
}

void ApLifeCycle::AddRssiSample(ApTrack* ap, int64_t t_ns, double rssi_dbm,
                                const Eigen::Vector3d& world_position) {
  const std::optional<Eigen::Vector3d> peak =
      ap->rssi.Update(t_ns, rssi_dbm, world_position, tuning_.rssi);
  if (!peak) return;
  // The paper's ≤ 0.1 m perturbation, deterministic per AP.
  const double a = 2.399963 * (ap->index + 1);
  const Eigen::Vector2d xy = peak->head<2>() + 0.07 * Eigen::Vector2d(std::cos(a), std::sin(a));
  Initialize(ap, xy, tuning_.rssi_init_sigma_m, t_ns);
}

void ApLifeCycle::Initialize(ApTrack* ap, const Eigen::Vector2d& xy, double prior_sigma_m,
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
  covariances_current_ = false;
}

TriangulationOptions ApLifeCycle::TriangulationOptionsFor(const ApTrack& ap) const {
  TriangulationOptions topt = tuning_.triangulation;
  topt.sigma_rad = options_.bearing_sigma_rad;
  topt.seed = tuning_.triangulation.seed + static_cast<uint64_t>(ap.index);  // per AP, reproducible
  return topt;
}

std::vector<Ray2> ApLifeCycle::CollectRays(const ApTrack& ap, const Window& window) const {
  std::vector<Ray2> rays;
  auto add_ray = [&](const Eigen::Isometry3d& wa, double z, bool ambiguous, int64_t t_ns) {
    if (model_.EndfireFactor(z, ambiguous) > 2.0)
      return;  // near end-fire: no use for a first guess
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
  for (const Keyframe& kf : window.keyframes) {
    for (const RawBearing* b : model_.Representatives(kf, ap.index)) {
      add_ray(MeasurementModel::WorldTArray(kf, *b), b->azimuth_rad, b->ambiguous, b->t_ns);
    }
  }
  return rays;
}

void ApLifeCycle::RemoveFromPrior(const ApTrack& ap, Window* window) {
  const BlockKey ap_key{BlockKind::kAp, ap.index};
  const BlockKey bias_key{BlockKind::kBias, ap.index};
  if (window->prior.Find(ap_key) < 0 && window->prior.Find(bias_key) < 0) return;
  std::unique_ptr<ceres::CostFunction> cost(MarginalPriorFactor::Create(window->prior));
  if (!cost) return;
  MarginalizationResult res = Marginalize(
      {{cost.get(), nullptr, PriorBlocks(window, &aps_, tuning_.first_estimate_jacobians)}},
      {ap_key, bias_key});
  if (res.ok) window->prior = std::move(res.prior);
}

void ApLifeCycle::TryInitialize(Window* window) {
  const int64_t now = window->keyframes.back().t_ns;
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
    const std::vector<Ray2> rays = CollectRays(ap, *window);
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
      RemoveFromPrior(ap, window);
      ++relocated_;
    }
    Initialize(&ap, res->position, -1.0, now);
  }
}

bool ApLifeCycle::AmbiguityDecided(const ApTrack& ap, const Window& window) const {
  // The estimate must explain its rays decisively better than any other
  // point (a mirror image, a ghost of end-fire garbage): the same margin as
  // the triangulation that placed it, on the rays available now.
  const std::vector<Ray2> rays = CollectRays(ap, window);
  // Too few usable rays (the maturity counts may take more than the
  // triangulation's rays) decide nothing.
  if (static_cast<int>(rays.size()) < tuning_.maturity_min_observations) return false;
  const TriangulationOptions topt = TriangulationOptionsFor(ap);
  const Eigen::Vector2d xy(ap.x[0], ap.x[1]);
  return BestAlternativeScore(rays, xy, topt) - ScoreRays(rays, xy, topt) >=
         topt.ambiguous_min_margin;
}

void ApLifeCycle::UpdateMaturity(Window* window) {
  // Per AP: its rays (fixed ones and the window's representatives) at the
  // current estimate. The inliers (|r| ≤ 2σ) give the horizontal information
  // (σ inflated for the remaining correlation); the inlier share says whether
  // the estimate explains its own data. Mature = consistent, precise enough,
  // old enough. A mature AP whose data stop agreeing with it is demoted (no
  // gating against it, its marginalized bearings become fixed rays again).
  for (ApTrack& ap : aps_) {
    if (ap.state != ApState::kActive) continue;
    const Eigen::Vector3d x(ap.x[0], ap.x[1], ap.x[2]);
    std::vector<Eigen::Vector2d> origins;
    std::vector<double> sigmas;
    int total = 0;
    bool any_ambiguous = false;
    auto consider = [&](const Eigen::Isometry3d& wa, double z, bool ambiguous, double sigma) {
      // A linear array's ray near end-fire (by its report or by the
      // estimate) carries no information and, with its inflated σ, would
      // agree with any estimate: it neither supports nor contradicts one.
      if (ambiguous && tuning_.maturity_max_endfire_factor > 0.0 &&
          std::max(model_.EndfireFactor(z, true),
                   model_.EndfireFactor(PredictBearing(wa, x, true), true)) >
              tuning_.maturity_max_endfire_factor) {
        return;
      }
      ++total;
      any_ambiguous = any_ambiguous || ambiguous;
      const double r = BearingResidual(wa, x, z - ap.bias, ambiguous);
      if (std::abs(r) > 2.0 * sigma) return;
      origins.push_back(wa.translation().head<2>());
      sigmas.push_back(sigma * tuning_.ray_sigma_inflation);
    };
    for (const FixedRay& r : ap.fixed_rays)
      consider(r.world_T_array, r.azimuth_rad, r.ambiguous, r.sigma_rad);
    for (const Keyframe& kf : window->keyframes) {
      for (const RawBearing* b : model_.Representatives(kf, ap.index)) {
        const Eigen::Isometry3d wa = MeasurementModel::WorldTArray(kf, *b);
        consider(wa, b->azimuth_rad, b->ambiguous, model_.BearingSigma(*b, wa, ap));
      }
    }
    // Divergence guard: an estimate far from every ray origin (an AP seen
    // from one side only can run away along its rays) starts over.
    double nearest = std::numeric_limits<double>::infinity();
    for (const FixedRay& r : ap.fixed_rays) {
      nearest = std::min(nearest, (r.world_T_array.translation() - x).head<2>().norm());
    }
    for (const Keyframe& kf : window->keyframes) {
      nearest = std::min(nearest, (ToIsometry(kf.x).translation() - x).head<2>().norm());
    }
    if (!ap.map_prior && nearest > tuning_.max_ap_range_m) {
      RemoveFromPrior(ap, window);
      ap.state = ApState::kBuffering;
      ap.mature = false;
      ap.init_prior_sigma_m = 0.0;
      ap.bias = 0.0;
      ap.bias_prior_mean = ap.bias_prior_sigma = 0.0;
      ap.rssi.Reset();
      ++relocated_;
      continue;
    }
    const Eigen::Matrix2d info = RayInformation(x.head<2>(), origins, sigmas);
    double sigma = 1e3;
    if (info.determinant() > 1e-12) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(info.inverse());
      sigma = std::sqrt(std::max(es.eigenvalues()[1], 0.0));
    }
    if (ap.map_prior) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(ap.map_prior->second.topLeftCorner<2, 2>());
      sigma = std::min(sigma, std::sqrt(std::max(es.eigenvalues()[1], 0.0)));
    }
    ap.ray_sigma_m = sigma;
    const double inlier_share = total > 0 ? static_cast<double>(origins.size()) / total : 0.0;
    if (tuning_.maturity_sigma_m <= 0.0) {
      ap.mature = true;
      ThinFixedRays(&ap.fixed_rays, tuning_.max_fixed_rays_mature);
    } else if (!ap.mature) {
      const double max_sigma = any_ambiguous && tuning_.maturity_sigma_ambiguous_m > 0.0
                                   ? tuning_.maturity_sigma_ambiguous_m
                                   : tuning_.maturity_sigma_m;
      ap.mature = sigma <= max_sigma && inlier_share >= tuning_.maturity_min_inlier_share &&
                  static_cast<int>(origins.size()) >= tuning_.maturity_min_observations &&
                  window->keyframes.back().t_ns - ap.initialized_ns >=
                      static_cast<int64_t>(1e9 * tuning_.maturity_min_age_s) &&
                  (!any_ambiguous || AmbiguityDecided(ap, *window));
      if (ap.mature) ThinFixedRays(&ap.fixed_rays, tuning_.max_fixed_rays_mature);
    } else if (!ap.map_prior && total >= tuning_.maturity_min_observations &&
               inlier_share < tuning_.demote_below_inlier_share) {
      ap.mature = false;
      ++demoted_;
    }
  }
}

void ApLifeCycle::UpdateDormancy(int64_t now_ns, Window* window) {
  const int64_t dormant_ns = static_cast<int64_t>(options_.ap_dormant_after_s * 1e9);
  for (ApTrack& ap : aps_) {
    if (ap.state != ApState::kActive || now_ns - ap.last_seen_ns < dormant_ns) continue;
    bool in_window = false;
    for (const Keyframe& kf : window->keyframes) {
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
      if (MeasurementModel::TooCloseForABearing(ap, r.world_T_array)) continue;
      if (with_bias) {
        add(FixedRayFactor::CreateWithBias(r), loss_, {ap_block, bias_block});
      } else {
        add(FixedRayFactor::Create(r), loss_, {ap_block});
      }
    }
    if (with_bias) add(model_.BiasPrior(ap), nullptr, {bias_block});
    const int idx = window->prior.Find(ap_block.key);
    const bool bias_in_prior = window->prior.Find(bias_block.key) >= 0;
    std::vector<BlockKey> others;
    if (idx >= 0 || bias_in_prior) {
      for (const BlockKey& key : window->prior.keys) {
        if (key != ap_block.key && key != bias_block.key) others.push_back(key);
      }
      if (ceres::CostFunction* c = MarginalPriorFactor::Create(window->prior))
        add(c, nullptr, PriorBlocks(window, &aps_, tuning_.first_estimate_jacobians));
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
      if (without.ok) window->prior = std::move(without.prior);
    }
    ap.map_prior = std::make_pair(Eigen::Vector3d(ap.x[0], ap.x[1], ap.x[2]), cov);
    ap.covariance = cov;
    ap.fixed_rays.clear();
    ap.init_prior_sigma_m = 0.0;
    ap.state = ApState::kDormant;
    covariances_current_ = false;
  }
}

std::vector<ApEstimate> ApLifeCycle::Map() const {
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

void ApLifeCycle::LoadMapEntry(int index, const ApEstimate& e) {
  ApTrack& ap = aps_[index];
  if (ap.state == ApState::kActive) return;  // the live estimate wins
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

std::vector<const double*> ApLifeCycle::CovarianceBlocks() const {
  std::vector<const double*> blocks;
  for (const ApTrack& ap : aps_) {
    if (ap.state == ApState::kActive) blocks.push_back(ap.x.data());
  }
  return blocks;
}

void ApLifeCycle::ReadCovariances(const ceres::Covariance& covariance) {
  for (ApTrack& ap : aps_) {
    if (ap.state != ApState::kActive) continue;
    double c[9];
    if (covariance.GetCovarianceBlock(ap.x.data(), ap.x.data(), c)) {
      ap.covariance = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c);
    }
  }
}

void ApLifeCycle::Reset(bool keep_map) {
  if (!keep_map) {
    aps_.clear();
    ap_index_.clear();
  } else {
    for (ApTrack& ap : aps_) {
      if (ap.state == ApState::kBuffering) {
        ap.rssi.Reset();
        ap.fixed_rays.clear();
        ap.observations = 0;
        continue;
      }
      ap.state = ApState::kDormant;
      ap.map_prior = std::make_pair(Eigen::Vector3d(ap.x[0], ap.x[1], ap.x[2]), ap.covariance);
      ap.fixed_rays.clear();
      ap.init_prior_sigma_m = 0.0;
    }
  }
  covariances_current_ = false;
}

}  // namespace viwid::est
