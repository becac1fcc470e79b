// Smoother: the Ceres problem over the window, the solve, AP maturity.
#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <ceres/normal_prior.h>
#include <ceres/solver.h>
#include <glog/logging.h>

#include "viwid/estimator/bearing_thinning.h"
#include "viwid/estimator/factors/bearing_factor.h"
#include "viwid/estimator/factors/marginal_prior_factor.h"
#include "viwid/estimator/factors/odometry_factor.h"
#include "viwid/estimator/factors/pose_prior_factor.h"
#include "viwid/estimator/factors/position_prior_factor.h"
#include "viwid/estimator/smoother.h"

namespace viwid::est {

Eigen::Isometry3d Smoother::WorldTArray(const Keyframe& kf, const RawBearing& b) const {
  return ToIsometry(kf.x) * b.k_T_array;
}

double Smoother::BearingSigma(const RawBearing& b) const { return b.sigma_rad; }

std::vector<const RawBearing*> Smoother::Representatives(const Keyframe& kf, int ap) const {
  std::vector<const RawBearing*> all;
  for (const RawBearing& b : kf.bearings) {
    if (b.ap == ap) all.push_back(&b);
  }
  if (!options_.thin_bearings_per_keyframe || all.size() <= 1) return all;
  // Compare directions in the keyframe's frame (azimuth + the yaw of the array
  // relative to the keyframe body), so rotation within the interval does not
  // spread the samples.
  std::vector<double> angles;
  angles.reserve(all.size());
  for (const RawBearing* b : all) angles.push_back(b->azimuth_rad + Yaw(b->k_T_array.linear()));
  return {all[CircularMedoid(angles)]};
}

void Smoother::BuildProblem(ceres::Problem* problem, bool for_covariance) {
  (void)for_covariance;
  for (Keyframe& kf : keyframes_) problem->AddParameterBlock(kf.x.data(), 7, pose_manifold_.get());
  Keyframe& first = keyframes_.front();
  if (anchor_keyframe_id_ == first.id) {
    const Matrix6d S = Matrix6d::Identity() / tuning_.anchor_sigma;
    problem->AddResidualBlock(PosePriorFactor::Create(anchor_pose_, S), nullptr, first.x.data());
  }
  for (size_t i = 1; i < keyframes_.size(); ++i) {
    Keyframe& kf = keyframes_[i];
    problem->AddResidualBlock(OdometryFactor::Create(kf.prev_T_this, kf.sqrt_info), nullptr,
                              keyframes_[i - 1].x.data(), kf.x.data());
  }
  const bool with_bias = tuning_.bias_prior_sigma_rad > 0.0;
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
          PositionPriorFactor::Create(Eigen::Vector3d(ap.init_prior_xy.x(), ap.init_prior_xy.y(), 0.0),
                                      Sxy),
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
      ceres::Matrix A(1, 1);
      A(0, 0) = 1.0 / tuning_.bias_prior_sigma_rad;
      ceres::Vector b(1);
      b(0) = 0.0;
      problem->AddResidualBlock(new ceres::NormalPrior(A, b), nullptr, &ap.bias);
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
  for (Keyframe& kf : keyframes_) {
    for (ApTrack& ap : aps_) {
      if (ap.state != ApState::kActive) continue;
      for (const RawBearing* b : Representatives(kf, ap.index)) {
        const Eigen::Isometry3d wa = WorldTArray(kf, *b);
        if ((Eigen::Vector2d(ap.x[0], ap.x[1]) - wa.translation().head<2>()).norm() < 0.2) continue;
        BearingConstants c{b->k_T_array, b->azimuth_rad, BearingSigma(*b), b->ambiguous};
        if (with_bias) {
          problem->AddResidualBlock(BearingFactor::CreateWithBias(c), loss_.get(), kf.x.data(),
                                    ap.x.data(), &ap.bias);
        } else {
          problem->AddResidualBlock(BearingFactor::Create(c), loss_.get(), kf.x.data(), ap.x.data());
        }
      }
    }
  }
  if (ceres::CostFunction* prior = MarginalPriorFactor::Create(prior_)) {
    std::vector<double*> blocks;
    for (const BlockKey& key : prior_.keys) {
      if (key.kind == BlockKind::kPose) {
        auto it = std::find_if(keyframes_.begin(), keyframes_.end(),
                               [&](const Keyframe& k) { return k.id == key.id; });
        CHECK(it != keyframes_.end()) << "prior refers to a pose outside the window";
        blocks.push_back(it->x.data());
      } else if (key.kind == BlockKind::kAp) {
        blocks.push_back(aps_.at(key.id).x.data());
      } else {
        blocks.push_back(&aps_.at(key.id).bias);
      }
    }
    problem->AddResidualBlock(prior, nullptr, blocks);
  }
}

void Smoother::Solve(int max_iterations) {
  if (keyframes_.empty()) return;
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  BuildProblem(&problem, false);

  // Snapshot: a failed or non-finite solve restores the last good state.
  std::vector<PoseBlock> kf_backup;
  kf_backup.reserve(keyframes_.size());
  for (const Keyframe& kf : keyframes_) kf_backup.push_back(kf.x);
  std::vector<std::array<double, 4>> ap_backup;
  for (const ApTrack& ap : aps_) ap_backup.push_back({ap.x[0], ap.x[1], ap.x[2], ap.bias});

  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type =
      tuning_.sparse_linear_solver ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
  so.max_num_iterations = max_iterations > 0 ? max_iterations : static_cast<int>(options_.max_iterations);
  so.max_solver_time_in_seconds = max_iterations > 0 ? 1e6 : options_.max_solve_time_s;
  so.num_threads = std::max<int>(1, static_cast<int>(options_.num_threads));
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  bool ok = summary.IsSolutionUsable() && std::isfinite(summary.final_cost);
  for (const Keyframe& kf : keyframes_) {
    for (double v : kf.x) ok = ok && std::isfinite(v);
  }
  for (const ApTrack& ap : aps_) {
    ok = ok && std::isfinite(ap.x[0]) && std::isfinite(ap.x[1]) && std::isfinite(ap.x[2]) &&
         std::isfinite(ap.bias);
  }
  if (!ok) {
    for (size_t i = 0; i < keyframes_.size(); ++i) keyframes_[i].x = kf_backup[i];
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
  stats_.num_parameter_blocks = static_cast<uint32_t>(problem.NumParameterBlocks());
  stats_.num_residual_blocks = static_cast<uint32_t>(problem.NumResidualBlocks());
  stats_.last_solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ap_cov_valid_ = false;
}

void Smoother::UpdateMaturity() {
  const double s = options_.bearing_sigma_rad * tuning_.ray_sigma_inflation;
  for (ApTrack& ap : aps_) {
    if (ap.state != ApState::kActive) continue;
    const Eigen::Vector2d p(ap.x[0], ap.x[1]);
    std::vector<Eigen::Vector2d> origins;
    for (const FixedRay& r : ap.fixed_rays) origins.push_back(r.world_T_array.translation().head<2>());
    for (const Keyframe& kf : keyframes_) {
      for (const RawBearing* b : Representatives(kf, ap.index)) {
        origins.push_back(WorldTArray(kf, *b).translation().head<2>());
      }
    }
    const Eigen::Matrix2d info = RayInformation(p, origins, std::vector<double>(origins.size(), s));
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
    if (!ap.mature && (tuning_.maturity_sigma_m <= 0.0 ||
                       (sigma <= tuning_.maturity_sigma_m &&
                        static_cast<int>(origins.size()) >= tuning_.maturity_min_observations &&
                        keyframes_.back().t_ns - ap.initialized_ns >=
                            static_cast<int64_t>(1e9 * tuning_.maturity_min_age_s)))) {
      ap.mature = true;
    }
  }
}

}  // namespace viwid::est
