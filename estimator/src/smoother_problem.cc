// Smoother: the Ceres problem over the window, the solve, AP maturity.
#include <ceres/normal_prior.h>
#include <ceres/solver.h>
#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "viwid/estimator/bearing_thinning.h"
#include "viwid/estimator/block_covariance.h"
#include "viwid/estimator/factors/bearing_factor.h"
#include "viwid/estimator/factors/fixed_ray_factor.h"
#include "viwid/estimator/factors/marginal_prior_factor.h"
#include "viwid/estimator/factors/odometry_factor.h"
#include "viwid/estimator/factors/pose_prior_factor.h"
#include "viwid/estimator/factors/position_prior_factor.h"
#include "viwid/estimator/factors/vertical_factor.h"
#include "viwid/estimator/smoother.h"

namespace viwid::est {

Eigen::Isometry3d Smoother::WorldTArray(const Keyframe& kf, const RawBearing& b) const {
  return ToIsometry(kf.x) * b.k_T_array;
}

double Smoother::EndfireFactor(double azimuth_rad, bool ambiguous) const {
  if (!ambiguous) return 1.0;
  // Angle from broadside of the front-folded direction.
  const double a = std::abs(std::asin(std::clamp(std::sin(azimuth_rad), -1.0, 1.0)));
  if (a <= tuning_.endfire_start_rad) return 1.0;
  const double x = (a - tuning_.endfire_start_rad) / (0.5 * M_PI - tuning_.endfire_start_rad);
  return 1.0 + tuning_.endfire_gain * x * x;
}

double Smoother::BearingSigma(const RawBearing& b, const Eigen::Isometry3d& world_T_array,
                              const ApTrack& ap) const {
  if (!b.ambiguous) return b.sigma_rad;
  double f = EndfireFactor(b.azimuth_rad, true);
  if (ap.state == ApState::kActive) {
    const Eigen::Vector3d x(ap.x[0], ap.x[1], ap.x[2]);
    f = std::max(f, EndfireFactor(PredictBearing(world_T_array, x), true));
  }
  return b.sigma_rad * f;
}

std::vector<const RawBearing*> Smoother::Representatives(const Keyframe& kf, int ap) const {
  if (!kf.representatives_valid) {
    kf.representatives.clear();
    std::map<int, std::vector<int>> by_ap;
    for (size_t i = 0; i < kf.bearings.size(); ++i)
      by_ap[kf.bearings[i].ap].push_back(static_cast<int>(i));
    for (auto& [a, idx] : by_ap) {
      if (!options_.thin_bearings_per_keyframe || idx.size() <= 1) {
        kf.representatives[a] = idx;
        continue;
      }
      // Compare directions in the keyframe's frame (azimuth + the yaw of the
      // array relative to the keyframe body), so rotation within the
      // interval does not spread the samples.
      std::vector<double> angles;
      angles.reserve(idx.size());
      for (int i : idx)
        angles.push_back(kf.bearings[i].azimuth_rad + Yaw(kf.bearings[i].k_T_array.linear()));
      kf.representatives[a] = {idx[CircularMedoid(angles)]};
    }
    kf.representatives_valid = true;
  }
  std::vector<const RawBearing*> out;
  auto it = kf.representatives.find(ap);
  if (it == kf.representatives.end()) return out;
  for (int i : it->second) out.push_back(&kf.bearings[i]);
  return out;
}

ceres::CostFunction* Smoother::BiasPrior(const ApTrack& ap) const {
  ceres::Matrix A(1, 1);
  A(0, 0) = 1.0 / (ap.bias_prior_sigma > 0.0 ? ap.bias_prior_sigma : options_.ap_bias_sigma_rad);
  ceres::Vector b(1);
  b(0) = ap.bias_prior_mean;
  return new ceres::NormalPrior(A, b);
}

ceres::CostFunction* Smoother::VerticalPrior(const Keyframe& kf) const {
  switch (options_.vertical) {
    case VerticalModel::kFollowOdometry:
      return VerticalFactor::Create(kf.odom_T_body, tuning_.vertical_z_sigma_m,
                                    tuning_.vertical_tilt_sigma_rad);
    case VerticalModel::kGround:
    case VerticalModel::kGravityOnly:
      return VerticalFactor::Create(kf.odom_T_body, 0.0, tuning_.vertical_tilt_sigma_rad);
    case VerticalModel::kFree:
      break;
  }
  return nullptr;
}

void Smoother::BuildProblem(ceres::Problem* problem) {
  for (Keyframe& kf : window_.keyframes) {
    problem->AddParameterBlock(kf.x.data(), 7, pose_manifold_.get());
    if (ceres::CostFunction* v = VerticalPrior(kf)) {
      problem->AddResidualBlock(v, nullptr, kf.x.data());
    }
  }
  Keyframe& first = window_.keyframes.front();
  if (window_.anchor_keyframe_id == first.id) {
    const Matrix6d S = Matrix6d::Identity() / tuning_.anchor_sigma;
    problem->AddResidualBlock(PosePriorFactor::Create(window_.anchor_pose, S), nullptr, first.x.data());
  }
  for (size_t i = 1; i < window_.keyframes.size(); ++i) {
    Keyframe& kf = window_.keyframes[i];
    problem->AddResidualBlock(OdometryFactor::Create(kf.prev_T_this, kf.sqrt_info), nullptr,
                              window_.keyframes[i - 1].x.data(), kf.x.data());
  }
  const bool with_bias = options_.ap_bias_sigma_rad > 0.0;
  for (ApTrack& ap : aps_) {
    if (ap.state != ApState::kActive) continue;
    problem->AddParameterBlock(ap.x.data(), 3);
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    S(2, 2) = 1.0 / options_.ap_height_sigma_m;
    problem->AddResidualBlock(
        PositionPriorFactor::Create(Eigen::Vector3d(0, 0, options_.ap_height_m), S), nullptr,
        ap.x.data());
    if (ap.init_prior_sigma_m > 0.0) {
      Eigen::Matrix3d Sxy = Eigen::Matrix3d::Zero();
      Sxy(0, 0) = Sxy(1, 1) = 1.0 / ap.init_prior_sigma_m;
      problem->AddResidualBlock(
          PositionPriorFactor::Create(
              Eigen::Vector3d(ap.init_prior_xy.x(), ap.init_prior_xy.y(), 0.0), Sxy),
          nullptr, ap.x.data());
    }
    if (ap.map_prior) {
      problem->AddResidualBlock(
          PositionPriorFactor::Create(ap.map_prior->first,
                                      PositionPriorFactor::SqrtInformation(ap.map_prior->second)),
          nullptr, ap.x.data());
    }
    if (with_bias) {
      problem->AddParameterBlock(&ap.bias, 1);
      problem->AddResidualBlock(BiasPrior(ap), nullptr, &ap.bias);
    }
    for (const FixedRay& ray : ap.fixed_rays) {
      if (with_bias) {
        problem->AddResidualBlock(FixedRayFactor::CreateWithBias(ray), loss_.get(), ap.x.data(),
                                  &ap.bias);
      } else {
        problem->AddResidualBlock(FixedRayFactor::Create(ray), loss_.get(), ap.x.data());
      }
    }
  }
  for (Keyframe& kf : window_.keyframes) {
    for (ApTrack& ap : aps_) {
      if (ap.state != ApState::kActive) continue;
      for (const RawBearing* b : Representatives(kf, ap.index)) {
        const Eigen::Isometry3d wa = WorldTArray(kf, *b);
        if ((Eigen::Vector2d(ap.x[0], ap.x[1]) - wa.translation().head<2>()).norm() < 0.2) continue;
        if (b->ambiguous && !ap.mature && tuning_.immature_ambiguous_rays_hold_pose) {
          // An immature AP seen by a linear array may sit in a wrong basin
          // (a mirror image, a ghost of end-fire garbage): its bearings
          // place the AP from the poses but do not move the poses — a ray
          // from the pose's current estimate, on the AP alone.
          FixedRay ray;
          ray.t_ns = b->t_ns;
          ray.world_T_array = wa;
          ray.azimuth_rad = b->azimuth_rad;
          ray.sigma_rad = BearingSigma(*b, wa, ap);
          ray.ambiguous = true;
          if (with_bias) {
            problem->AddResidualBlock(FixedRayFactor::CreateWithBias(ray), loss_.get(), ap.x.data(),
                                      &ap.bias);
          } else {
            problem->AddResidualBlock(FixedRayFactor::Create(ray), loss_.get(), ap.x.data());
          }
          continue;
        }
        BearingConstants c{b->k_T_array, b->azimuth_rad, BearingSigma(*b, wa, ap), b->ambiguous};
        if (with_bias) {
          problem->AddResidualBlock(BearingFactor::CreateWithBias(c), loss_.get(), kf.x.data(),
                                    ap.x.data(), &ap.bias);
        } else {
          problem->AddResidualBlock(BearingFactor::Create(c), loss_.get(), kf.x.data(),
                                    ap.x.data());
        }
      }
    }
  }
  if (ceres::CostFunction* prior = MarginalPriorFactor::Create(window_.prior)) {
    std::vector<double*> blocks;
    for (const BlockRef& ref : PriorBlocks()) blocks.push_back(ref.values);
    problem->AddResidualBlock(prior, nullptr, blocks);
  }
}

void Smoother::Solve(int max_iterations) {
  if (window_.keyframes.empty()) return;
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  BuildProblem(&problem);

  // Snapshot: a failed or non-finite solve restores the last good state.
  std::vector<PoseBlock> kf_backup;
  kf_backup.reserve(window_.keyframes.size());
  for (const Keyframe& kf : window_.keyframes) kf_backup.push_back(kf.x);
  std::vector<std::array<double, 4>> ap_backup;
  for (const ApTrack& ap : aps_) ap_backup.push_back({ap.x[0], ap.x[1], ap.x[2], ap.bias});

  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type =
      tuning_.sparse_linear_solver ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
  so.max_num_iterations =
      max_iterations > 0 ? max_iterations : static_cast<int>(options_.max_iterations);
  so.max_solver_time_in_seconds = max_iterations > 0 ? 1e6 : options_.max_solve_time_s;
  so.num_threads = std::max<int>(1, static_cast<int>(options_.num_threads));
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  bool ok = summary.IsSolutionUsable() && std::isfinite(summary.final_cost);
  for (const Keyframe& kf : window_.keyframes) {
    for (double v : kf.x) ok = ok && std::isfinite(v);
  }
  for (const ApTrack& ap : aps_) {
    ok = ok && std::isfinite(ap.x[0]) && std::isfinite(ap.x[1]) && std::isfinite(ap.x[2]) &&
         std::isfinite(ap.bias);
  }
  if (!ok) {
    for (size_t i = 0; i < window_.keyframes.size(); ++i) window_.keyframes[i].x = kf_backup[i];
    for (size_t i = 0; i < aps_.size(); ++i) {
      aps_[i].x = {ap_backup[i][0], ap_backup[i][1], ap_backup[i][2]};
      aps_[i].bias = ap_backup[i][3];
    }
    ++stats_.solve_failures;
    degraded_ = true;
    LOG_EVERY_N(WARNING, 100) << "estimator solve unusable: " << summary.BriefReport();
  } else {
    degraded_ = false;
  }
  ++stats_.solves;
  stats_.last_solve_iterations = static_cast<uint32_t>(summary.iterations.size());
  stats_.num_parameter_blocks = static_cast<uint32_t>(problem.NumParameterBlocks());
  stats_.num_residual_blocks = static_cast<uint32_t>(problem.NumResidualBlocks());
  stats_.last_solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ap_cov_valid_ = false;
  // The published pose's covariance: the newest keyframe's marginal, on this
  // problem while it is alive (block_covariance.h; it only evaluates, the
  // estimate is not touched). Not after a failed solve.
  solved_newest_id_ = window_.keyframes.back().id;
  solved_newest_cov_.reset();
  if (ok && options_.pose_covariance) {
    // Elimination order: poses oldest first, every other block, the newest
    // pose last. "Every other" comes from the problem itself, not from the
    // active APs: the marginal prior may still hold a block of an AP that is
    // no longer active (a failed Marginalize in RemoveApFromPrior or at
    // dormancy keeps it), and an order that misses it never matches.
    std::vector<double*> poses;
    poses.reserve(window_.keyframes.size());
    for (Keyframe& kf : window_.keyframes) poses.push_back(kf.x.data());
    const std::vector<double*> order = PoseChainOrder(&problem, poses);
    if (std::optional<Eigen::MatrixXd> c = LastBlockMarginalCovariance(&problem, order)) {
      solved_newest_cov_ = Matrix6d(*c);
    } else {
      ++stats_.pose_covariance_unavailable;
    }
  }
}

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
          std::max(EndfireFactor(z, true), EndfireFactor(PredictBearing(wa, x), true)) >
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
      for (const RawBearing* b : Representatives(kf, ap.index)) {
        const Eigen::Isometry3d wa = WorldTArray(kf, *b);
        consider(wa, b->azimuth_rad, b->ambiguous, BearingSigma(*b, wa, ap));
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
