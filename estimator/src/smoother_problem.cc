// Smoother: AP maturity (moves to the AP life cycle next).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "viwid/estimator/factors/bearing_factor.h"
#include "viwid/estimator/smoother.h"

namespace viwid::est {

bool Smoother::AmbiguityDecided(const ApTrack& ap) const {
  // The estimate must explain its rays decisively better than any other
  // point (a mirror image, a ghost of end-fire garbage): the same margin as
  // the triangulation that placed it, on the rays available now.
  const std::vector<Ray2> rays = CollectRays(ap);
  // Too few usable rays (the maturity counts may take more than the
  // triangulation's rays) decide nothing.
  if (static_cast<int>(rays.size()) < tuning_.maturity_min_observations) return false;
  const TriangulationOptions topt = TriangulationOptionsFor(ap);
  const Eigen::Vector2d xy(ap.x[0], ap.x[1]);
  return BestAlternativeScore(rays, xy, topt) - ScoreRays(rays, xy, topt) >=
         topt.ambiguous_min_margin;
}

void Smoother::UpdateMaturity() {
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
          std::max(model_.EndfireFactor(z, true), model_.EndfireFactor(PredictBearing(wa, x), true)) >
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
    for (const Keyframe& kf : window_.keyframes) {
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
    for (const Keyframe& kf : window_.keyframes) {
      nearest = std::min(nearest, (ToIsometry(kf.x).translation() - x).head<2>().norm());
    }
    if (!ap.map_prior && nearest > tuning_.max_ap_range_m) {
      RemoveApFromPrior(ap);
      ap.state = ApState::kBuffering;
      ap.mature = false;
      ap.init_prior_sigma_m = 0.0;
      ap.bias = 0.0;
      ap.bias_prior_mean = ap.bias_prior_sigma = 0.0;
      ap.rssi.Reset();
      ++stats_.aps_relocated;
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
      ThinFixedRays(&ap, tuning_.max_fixed_rays_mature);
    } else if (!ap.mature) {
      const double max_sigma = any_ambiguous && tuning_.maturity_sigma_ambiguous_m > 0.0
                                   ? tuning_.maturity_sigma_ambiguous_m
                                   : tuning_.maturity_sigma_m;
      ap.mature = sigma <= max_sigma && inlier_share >= tuning_.maturity_min_inlier_share &&
                  static_cast<int>(origins.size()) >= tuning_.maturity_min_observations &&
                  window_.keyframes.back().t_ns - ap.initialized_ns >=
                      static_cast<int64_t>(1e9 * tuning_.maturity_min_age_s) &&
                  (!any_ambiguous || AmbiguityDecided(ap));
      if (ap.mature) ThinFixedRays(&ap, tuning_.max_fixed_rays_mature);
    } else if (!ap.map_prior && total >= tuning_.maturity_min_observations &&
               inlier_share < tuning_.demote_below_inlier_share) {
      ap.mature = false;
      ++stats_.aps_demoted;
    }
  }
}

}  // namespace viwid::est
