// The window's Ceres problem, built anew for every solve from the keyframes,
// the active APs and the marginalization prior, and the solve itself (fuse's
// Optimizer role, without the window policy). It owns no estimation state:
// the estimates live in the Window and the AP table, which the solve updates
// in place (or leaves as they were when the solve fails); the Smoother turns
// the report into its statistics and the published covariance.
//
// Factors, in this order (the order is part of the result: Ceres' solution
// depends on it): per keyframe its vertical prior; the anchor; the odometry
// chain; per active AP its height prior, initialization prior, map prior,
// bias prior and fixed-pose rays; per keyframe and active AP the
// representative bearings; the marginalization prior.
#pragma once

#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "viwid/estimator/measurement_model.h"
#include "viwid/estimator/options.h"
#include "viwid/estimator/tuning.h"
#include "viwid/estimator/window_state.h"

namespace viwid::est {

// What a solve did (ProblemBuilder::Solve).
struct SolveReport {
  bool ok = false;  // false: the estimates were restored to their values before
  uint32_t iterations = 0;
  uint32_t parameter_blocks = 0;
  uint32_t residual_blocks = 0;
  // The newest keyframe's tangent covariance (options.pose_covariance, after
  // a good solve); unset with covariance_unavailable when it could not be
  // computed.
  std::optional<Matrix6d> newest_covariance;
  bool covariance_unavailable = false;
};

class ProblemBuilder {
 public:
  // All must outlive the builder (the Smoother's members); the manifold and
  // the loss (may be null) are shared with the marginalization's factors.
  ProblemBuilder(const EstimatorOptions& options, const EstimatorTuning& tuning,
                 const MeasurementModel& model, ceres::Manifold* pose_manifold,
                 ceres::LossFunction* loss)
      : options_(options),
        tuning_(tuning),
        model_(model),
        pose_manifold_(pose_manifold),
        loss_(loss) {}

  // Adds the window's factors to `problem` (which must not own the manifold
  // and the loss). The parameter blocks are the window's and the APs' memory.
  // The residual block of one of an AP's fixed rays, and which ray
  // (its index in ApTrack::fixed_rays).
  struct FixedRayBlock {
    size_t ray = 0;
    ceres::ResidualBlockId id = nullptr;
  };
  // The fixed-ray blocks of each active AP, by AP index.
  using FixedRayBlocks = std::map<int, std::vector<FixedRayBlock>>;
  // `fixed_ray_blocks` (optional) receives them.
  void Build(Window* window, std::vector<ApTrack>* aps, ceres::Problem* problem,
             FixedRayBlocks* fixed_ray_blocks = nullptr) const;
  // Builds and solves (max_iterations ≤ 0: the options' limits in iterations
  // and time). The window must not be empty.
  SolveReport Solve(Window* window, std::vector<ApTrack>* aps, int max_iterations) const;
  // ceres::Covariance (sparse QR) over the window problem for the blocks'
  // own covariances; `read` is called with it while the problem is alive.
  // False (read not called) when the covariance cannot be computed (rank
  // deficient problem) or there is nothing to compute.
  bool WithCovariance(Window* window, std::vector<ApTrack>* aps,
                      const std::vector<const double*>& blocks,
                      const std::function<void(const ceres::Covariance&)>& read) const;

 private:
  // Per active AP with fixed rays, the rays' information with their shared
  // pose error (fixed_ray_information.h) as one factor: what the covariances
  // (the published pose's, the APs') count instead of the rays themselves.
  // The rays are evaluated from their blocks in `problem`. Returns the
  // rays' blocks that a factor now stands for (to leave out).
  std::vector<ceres::ResidualBlockId> AddFixedRayCovarianceFactors(
      std::vector<ApTrack>* aps, const FixedRayBlocks& fixed_ray_blocks,
      ceres::Problem* problem) const;

  const EstimatorOptions& options_;
  const EstimatorTuning& tuning_;
  const MeasurementModel& model_;
  ceres::Manifold* pose_manifold_;
  ceres::LossFunction* loss_;
};

}  // namespace viwid::est
