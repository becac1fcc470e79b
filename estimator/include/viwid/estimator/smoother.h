// The engine behind Estimator (estimator.h), as the coordinator of the
// parts that each do one job on the window (window_state.h):
//   WindowPolicy (window_policy.h): when a keyframe is due, when the window
//     is too long;
//   ApLifeCycle (ap_life_cycle.h): the AP table — initialization, maturity,
//     relocation, dormancy, the map;
//   ProblemBuilder (problem_builder.h): the Ceres problem over the window and
//     its solve;
//   WindowMarginalizer (window_marginalization.h): the oldest keyframe into
//     the prior or fixed-pose rays;
//   MeasurementModel (measurement_model.h): a bearing's σ and representatives,
//     the same for all of them.
// The Smoother itself checks and buffers the inputs (odometry, bearings and
// their gate), creates keyframes, runs the parts in order after each one,
// keeps the published reference pose and its covariance, and counts.
// Exposed (beyond the facade) so that tests can inspect the window, the
// prior and the marginalization decisions.
#pragma once

#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "viwid/estimator/ap_life_cycle.h"
#include "viwid/estimator/estimator.h"
#include "viwid/estimator/factors/fixed_ray_factor.h"
#include "viwid/estimator/marginalization.h"
#include "viwid/estimator/measurement_model.h"
#include "viwid/estimator/odometry_buffer.h"
#include "viwid/estimator/pose.h"
#include "viwid/estimator/problem_builder.h"
#include "viwid/estimator/tuning.h"
#include "viwid/estimator/window_marginalization.h"
#include "viwid/estimator/window_policy.h"
#include "viwid/estimator/window_state.h"

namespace viwid::est {

class Smoother {
 public:
  Smoother(const EstimatorOptions& options, const EstimatorTuning& tuning);
  ~Smoother();

  PoseOutput AddOdometry(const OdometrySample& sample, InputResult* result);
  InputResult AddBearing(const BearingMeasurement& bearing);

  Eigen::Isometry3d MapToOdom() const { return map_T_odom_; }
  PoseOutput CorrectedPose(const OdometrySample& sample) const;
  std::vector<std::pair<int64_t, Eigen::Isometry3d>> WindowPoses() const;
  std::vector<ApEstimate> ApMap() const;
  void LoadApMap(const std::vector<ApEstimate>& aps);
  void Reset(bool keep_map);
  EstimatorStats Stats() const;
  const EstimatorOptions& options() const { return options_; }
  const EstimatorTuning& tuning() const { return tuning_; }

  // Diagnostics.
  const std::deque<Keyframe>& keyframes() const { return window_.keyframes; }
  const MarginalPrior& prior() const { return window_.prior; }
  const std::vector<ApTrack>& aps() const { return aps_.tracks(); }
  const std::vector<MarginalizedBearing>& marginalized_bearings() const {
    return marginalizer_.bearings();
  }
  const std::vector<std::pair<int64_t, Eigen::Isometry3d>>& marginalized_poses() const {
    return marginalizer_.poses();
  }
  // ceres::Covariance (sparse QR) over the window problem for the blocks'
  // own covariances; `read` is called with it while the problem is alive.
  // False (read not called) when the covariance cannot be computed (rank
  // deficient problem). Public for the tests' reference covariances.
  bool WithWindowCovariance(const std::vector<const double*>& blocks,
                            const std::function<void(const ceres::Covariance&)>& read) const;
  // Forces a solve now (batch references call it once at the end).
  void Solve(int max_iterations = -1);

 private:
  struct Pending {
    BearingMeasurement b;
    int ap;
  };
  // ApLifeCycle::FindOrCreate, and the pending bearings of an evicted slot
  // dropped.
  int FindOrCreateAp(const std::string& id, int64_t t_ns, InputResult* reject);
  InputResult ProcessBearing(const BearingMeasurement& b, int ap);
  void CreateKeyframe(const OdometrySample& s);
  void AfterKeyframe();
  // WindowMarginalizer::MarginalizeOldest, and the odometry before the new
  // oldest keyframe dropped.
  void MarginalizeOldest();
  // The active APs' covariances from the window problem, when not current.
  void ComputeApCovariances() const;
  // map_T_odom_ from keyframe kf, and the published covariance's reference:
  // kf's covariance (tangent, from the solve; nullopt: unknown) in the body
  // convention and the odometry composed since kf.
  void SetReference(const Keyframe& kf, const std::optional<Matrix6d>& tangent_cov);

  EstimatorOptions options_;
  EstimatorTuning tuning_;
  std::unique_ptr<ceres::Manifold> pose_manifold_;
  std::unique_ptr<ceres::LossFunction> loss_;

  WindowPolicy policy_{options_};
  MeasurementModel model_{options_, tuning_};
  ProblemBuilder builder_{options_, tuning_, model_, pose_manifold_.get(), loss_.get()};
  ApLifeCycle aps_{options_, tuning_, model_, loss_.get()};
  WindowMarginalizer marginalizer_{options_, tuning_, model_, pose_manifold_.get(), loss_.get()};

  OdometryBuffer odometry_;
  Window window_;
  std::deque<Pending> pending_;
  int64_t next_keyframe_id_ = 0;

  Eigen::Isometry3d map_T_odom_ = Eigen::Isometry3d::Identity();
  // The published covariance (pose_covariance.h): the newest keyframe's
  // tangent covariance from the last solve (with its keyframe id), and the
  // reference keyframe of map_T_odom_: its body-frame covariance and the
  // odometry since it (O(1) per sample).
  std::optional<Matrix6d> solved_newest_cov_;
  int64_t solved_newest_id_ = -1;
  std::optional<Matrix6d> reference_cov_;
  std::optional<IncrementComposer> since_reference_;
  int64_t last_odometry_ns_ = 0;
  bool degraded_ = false;
  EstimatorStats stats_;  // but aps_evicted (the AP life cycle's)
};

}  // namespace viwid::est
