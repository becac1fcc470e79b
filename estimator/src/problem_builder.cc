// The window's Ceres problem and its solve (problem_builder.h).
#include "viwid/estimator/problem_builder.h"

#include <ceres/solver.h>
#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_set>

#include "viwid/estimator/block_covariance.h"
#include "viwid/estimator/factors/bearing_factor.h"
#include "viwid/estimator/factors/fixed_ray_factor.h"
#include "viwid/estimator/factors/marginal_prior_factor.h"
#include "viwid/estimator/factors/odometry_factor.h"
#include "viwid/estimator/factors/pose_prior_factor.h"
#include "viwid/estimator/factors/position_prior_factor.h"
#include "viwid/estimator/fixed_ray_information.h"
#include "viwid/estimator/prior_blocks.h"

namespace viwid::est {

void ProblemBuilder::Build(Window* window, std::vector<ApTrack>* aps, ceres::Problem* problem,
                           FixedRayBlocks* fixed_ray_blocks) const {
  std::deque<Keyframe>& keyframes = window->keyframes;
  for (Keyframe& kf : keyframes) {
    problem->AddParameterBlock(kf.x.data(), 7, pose_manifold_);
    if (ceres::CostFunction* v = model_.VerticalPrior(kf)) {
      problem->AddResidualBlock(v, nullptr, kf.x.data());
    }
  }
  Keyframe& first = keyframes.front();
  if (window->anchor_keyframe_id == first.id) {
    const Matrix6d S = Matrix6d::Identity() / tuning_.anchor_sigma;
    problem->AddResidualBlock(PosePriorFactor::Create(window->anchor_pose, S), nullptr,
                              first.x.data());
  }
  for (size_t i = 1; i < keyframes.size(); ++i) {
    Keyframe& kf = keyframes[i];
    problem->AddResidualBlock(OdometryFactor::Create(kf.prev_T_this, kf.sqrt_info), nullptr,
                              keyframes[i - 1].x.data(), kf.x.data());
  }
  const bool with_bias = options_.ap_bias_sigma_rad > 0.0;
  for (ApTrack& ap : *aps) {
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
      problem->AddResidualBlock(model_.BiasPrior(ap), nullptr, &ap.bias);
    }
    for (size_t i = 0; i < ap.fixed_rays.size(); ++i) {
      const FixedRay& ray = ap.fixed_rays[i];
      if (MeasurementModel::TooCloseForABearing(ap, ray.world_T_array)) continue;
      const ceres::ResidualBlockId id =
          with_bias ? problem->AddResidualBlock(FixedRayFactor::CreateWithBias(ray), loss_,
                                                ap.x.data(), &ap.bias)
                    : problem->AddResidualBlock(FixedRayFactor::Create(ray), loss_, ap.x.data());
      if (fixed_ray_blocks != nullptr) (*fixed_ray_blocks)[ap.index].push_back({i, id});
    }
  }
  for (Keyframe& kf : keyframes) {
    for (ApTrack& ap : *aps) {
      if (ap.state != ApState::kActive) continue;
      for (const RawBearing* b : model_.Representatives(kf, ap.index)) {
        const Eigen::Isometry3d wa = MeasurementModel::WorldTArray(kf, *b);
        if (MeasurementModel::TooCloseForABearing(ap, wa)) continue;
        if (b->ambiguous && !ap.mature && tuning_.immature_ambiguous_rays_hold_pose) {
          // An immature AP seen by a linear array may sit in a wrong basin
          // (a mirror image, a ghost of end-fire garbage): its bearings
          // place the AP from the poses but do not move the poses — a ray
          // from the pose's current estimate, on the AP alone.
          FixedRay ray;
          ray.t_ns = b->t_ns;
          ray.world_T_array = wa;
          ray.azimuth_rad = b->azimuth_rad;
          ray.sigma_rad = model_.BearingSigma(*b, wa, ap);
          ray.ambiguous = true;
          if (with_bias) {
            problem->AddResidualBlock(FixedRayFactor::CreateWithBias(ray), loss_, ap.x.data(),
                                      &ap.bias);
          } else {
            problem->AddResidualBlock(FixedRayFactor::Create(ray), loss_, ap.x.data());
          }
          continue;
        }
        BearingConstants c{b->k_T_array, b->azimuth_rad, model_.BearingSigma(*b, wa, ap),
                           b->ambiguous};
        if (with_bias) {
          problem->AddResidualBlock(BearingFactor::CreateWithBias(c), loss_, kf.x.data(),
                                    ap.x.data(), &ap.bias);
        } else {
          problem->AddResidualBlock(BearingFactor::Create(c), loss_, kf.x.data(), ap.x.data());
        }
      }
    }
  }
  if (ceres::CostFunction* prior = MarginalPriorFactor::Create(window->prior)) {
    std::vector<double*> blocks;
    for (const BlockRef& ref : PriorBlocks(window, aps, tuning_.first_estimate_jacobians))
      blocks.push_back(ref.values);
    problem->AddResidualBlock(prior, nullptr, blocks);
  }
}

SolveReport ProblemBuilder::Solve(Window* window, std::vector<ApTrack>* aps,
                                  int max_iterations) const {
  std::deque<Keyframe>& keyframes = window->keyframes;
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  FixedRayBlocks fixed_ray_blocks;
  Build(window, aps, &problem, &fixed_ray_blocks);

  // Snapshot: a failed or non-finite solve restores the last good state.
  std::vector<PoseBlock> kf_backup;
  kf_backup.reserve(keyframes.size());
  for (const Keyframe& kf : keyframes) kf_backup.push_back(kf.x);
  std::vector<std::array<double, 4>> ap_backup;
  for (const ApTrack& ap : *aps) ap_backup.push_back({ap.x[0], ap.x[1], ap.x[2], ap.bias});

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
  for (const Keyframe& kf : keyframes) {
    for (double v : kf.x) ok = ok && std::isfinite(v);
  }
  for (const ApTrack& ap : *aps) {
    ok = ok && std::isfinite(ap.x[0]) && std::isfinite(ap.x[1]) && std::isfinite(ap.x[2]) &&
         std::isfinite(ap.bias);
  }
  if (!ok) {
    for (size_t i = 0; i < keyframes.size(); ++i) keyframes[i].x = kf_backup[i];
    for (size_t i = 0; i < aps->size(); ++i) {
      (*aps)[i].x = {ap_backup[i][0], ap_backup[i][1], ap_backup[i][2]};
      (*aps)[i].bias = ap_backup[i][3];
    }
    LOG_EVERY_N(WARNING, 100) << "estimator solve unusable: " << summary.BriefReport();
  }
  SolveReport report;
  report.ok = ok;
  report.iterations = static_cast<uint32_t>(summary.iterations.size());
  report.parameter_blocks = static_cast<uint32_t>(problem.NumParameterBlocks());
  report.residual_blocks = static_cast<uint32_t>(problem.NumResidualBlocks());
  // The published pose's covariance: the newest keyframe's marginal, on this
  // problem while it is alive (block_covariance.h; it only evaluates, the
  // estimate is not touched). Not after a failed solve.
  if (ok && options_.pose_covariance) {
    // Elimination order: poses oldest first, every other block, the newest
    // pose last. "Every other" comes from the problem itself, not from the
    // active APs: the marginal prior may still hold a block of an AP that is
    // no longer active (a failed Marginalize in ApLifeCycle::RemoveFromPrior or at
    // dormancy keeps it), and an order that misses it never matches.
    std::vector<double*> poses;
    poses.reserve(keyframes.size());
    for (Keyframe& kf : keyframes) poses.push_back(kf.x.data());
    // The fixed rays are counted with their shared pose error: each AP's as
    // one summary factor, evaluated instead of them.
    const std::vector<ceres::ResidualBlockId> replaced =
        AddFixedRayCovarianceFactors(aps, fixed_ray_blocks, &problem);
    std::vector<ceres::ResidualBlockId> evaluated;
    problem.GetResidualBlocks(&evaluated);
    const std::unordered_set<ceres::ResidualBlockId> rays(replaced.begin(), replaced.end());
    evaluated.erase(std::remove_if(evaluated.begin(), evaluated.end(),
                                   [&](ceres::ResidualBlockId id) { return rays.count(id) > 0; }),
                    evaluated.end());
    const std::vector<double*> order = PoseChainOrder(&problem, poses);
    if (std::optional<Eigen::MatrixXd> c =
            LastBlockMarginalCovariance(&problem, order, &evaluated)) {
      report.newest_covariance = Matrix6d(*c);
    } else {
      report.covariance_unavailable = true;
    }
  }
  return report;
}

bool ProblemBuilder::WithCovariance(
    Window* window, std::vector<ApTrack>* aps, const std::vector<const double*>& blocks,
    const std::function<void(const ceres::Covariance&)>& read) const {
  if (window->keyframes.empty() || blocks.empty()) return false;
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.enable_fast_removal = true;
  ceres::Problem problem(po);
  FixedRayBlocks fixed_ray_blocks;
  Build(window, aps, &problem, &fixed_ray_blocks);
  for (ceres::ResidualBlockId id : AddFixedRayCovarianceFactors(aps, fixed_ray_blocks, &problem)) {
    problem.RemoveResidualBlock(id);
  }
  std::vector<std::pair<const double*, const double*>> pairs;
  pairs.reserve(blocks.size());
  for (const double* b : blocks) pairs.emplace_back(b, b);
  // Sparse QR: the problem is a chain of poses plus a few APs (dense SVD is
  // cubic in the number of parameters, fatal for the unbounded batch mode).
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(co);
  if (!covariance.Compute(pairs, &problem)) return false;
  read(covariance);
  return true;
}

std::vector<ceres::ResidualBlockId> ProblemBuilder::AddFixedRayCovarianceFactors(
    std::vector<ApTrack>* aps, const FixedRayBlocks& fixed_ray_blocks,
    ceres::Problem* problem) const {
  const bool with_bias = options_.ap_bias_sigma_rad > 0.0;
  std::vector<ceres::ResidualBlockId> replaced;
  for (ApTrack& ap : *aps) {
    const auto rays = fixed_ray_blocks.find(ap.index);
    if (rays == fixed_ray_blocks.end()) continue;
    std::vector<size_t> indices;
    std::vector<ceres::ResidualBlockId> block_of(ap.fixed_rays.size(), nullptr);
    for (const FixedRayBlock& block : rays->second) {
      indices.push_back(block.ray);
      block_of[block.ray] = block.id;
    }
    // Evaluated as the problem holds them (no loss: the prior weighs them).
    const FixedRayEvaluator evaluate = [&](size_t ray, double* r, double* j_ap, double* j_bias) {
      double* jacobians[2] = {j_ap, j_bias};
      return problem->EvaluateResidualBlock(block_of[ray], false, nullptr, r, jacobians);
    };
    // Without a summary (a ray not evaluable) the AP keeps its rays.
    const std::optional<MarginalPrior> prior =
        FixedRayCovariancePrior(ap, with_bias, loss_, indices, evaluate);
    if (!prior) continue;
    ceres::CostFunction* factor = MarginalPriorFactor::Create(*prior);
    if (factor == nullptr) continue;
    if (with_bias) {
      problem->AddResidualBlock(factor, nullptr, ap.x.data(), &ap.bias);
    } else {
      problem->AddResidualBlock(factor, nullptr, ap.x.data());
    }
    for (const FixedRayBlock& block : rays->second) replaced.push_back(block.id);
  }
  return replaced;
}

}  // namespace viwid::est
