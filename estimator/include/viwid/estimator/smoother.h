// The engine behind Estimator (estimator.h): window bookkeeping, problem
// construction, solve, marginalization and AP life cycle. Exposed (beyond
// the facade) so that tests can inspect the window, the prior and the
// marginalization decisions.
//
// Life of a bearing: AddBearing → pending until odometry covers its time →
// attached to the keyframe at or before its time with the odometry increment
// to its time (k_T_array) → [AP buffering: kept for initialization | AP
// active and mature: gated against the prediction] → in the problem as one
// representative per AP per keyframe (circular medoid) → when its keyframe
// is marginalized: into the prior (AP mature, inlier) or a fixed-pose ray
// (AP immature or not yet initialized) or dropped (outlier).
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

#include "viwid/estimator/ap_initializer.h"
#include "viwid/estimator/estimator.h"
#include "viwid/estimator/factors/fixed_ray_factor.h"
#include "viwid/estimator/marginalization.h"
#include "viwid/estimator/odometry_buffer.h"
#include "viwid/estimator/pose.h"
#include "viwid/estimator/tuning.h"

namespace viwid::est {

struct RawBearing {
  int64_t t_ns = 0;
  int ap = -1;
  double azimuth_rad = 0.0;
  double sigma_rad = 0.0;
  bool ambiguous = false;
  Eigen::Isometry3d k_T_array = Eigen::Isometry3d::Identity();  // keyframe body <- array at t
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

struct Keyframe {
  int64_t id = 0;
  int64_t t_ns = 0;
  Eigen::Isometry3d odom_T_body = Eigen::Isometry3d::Identity();
  PoseBlock x{};  // world <- body estimate
  // Odometry factor from the previous keyframe (absent for the first one).
  bool has_prev = false;
  Eigen::Isometry3d prev_T_this = Eigen::Isometry3d::Identity();
  Matrix6d sqrt_info = Matrix6d::Identity();
  // Marginal covariance of x in the pose's tangent space, computed just
  // before the keyframe leaves the window when its bearings will become
  // fixed-pose rays (fixed_ray_sigma.h); unset: the constants are used.
  std::optional<Matrix6d> marginal_covariance;
  std::vector<RawBearing> bearings;  // all APs, arrival order
  // Representatives (indices into bearings) per AP, computed on demand and
  // dropped when a bearing is added (Smoother::Representatives).
  mutable std::map<int, std::vector<int>> representatives;
  mutable bool representatives_valid = false;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

struct ApTrack {
  std::string id;
  int index = 0;
  ApState state = ApState::kBuffering;
  std::array<double, 3> x{};
  double bias = 0.0;
  bool mature = false;
  // Persistent-map prior (dormant or loaded AP seen again): its information
  // lives only here; the AP is not in the marginalization prior meanwhile.
  std::optional<std::pair<Eigen::Vector3d, Eigen::Matrix3d>> map_prior;
  // The bias's prior (mean, σ rad): N(0, ap_bias_sigma_rad) until the AP
  // goes dormant, then its marginal from then (kept with the map entry, so
  // an AP seen again does not restart its bias from zero: a bias restarted
  // from zero is pulled by the first few bearings and turns the heading).
  double bias_prior_mean = 0.0;
  double bias_prior_sigma = 0.0;  // 0: ap_bias_sigma_rad
  // Loose horizontal prior from initialization (σ m), 0 = none.
  double init_prior_sigma_m = 0.0;
  Eigen::Vector2d init_prior_xy = Eigen::Vector2d::Zero();
  std::vector<FixedRay> fixed_rays;
  RssiPeakTracker rssi;
  // Triangulation candidate awaiting confirmation (see TryInitializeAps).
  std::optional<Eigen::Vector2d> candidate;
  int64_t candidate_ns = 0;
  int64_t last_triangulation_ns = 0;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity() * 100.0;
  double ray_sigma_m = 1e3;  // horizontal σ from the ray geometry (maturity)
  uint64_t observations = 0;
  uint64_t bearings_gated = 0;  // refused by the gate
  int64_t first_seen_ns = 0;
  int64_t last_seen_ns = 0;
  int64_t initialized_ns = 0;
  // Arrival order of the AP's newest bearing (Smoother::bearings_heard_): the
  // eviction's recency (ap_eviction.h), not the sender's chosen sensor time.
  uint64_t heard_seq = 0;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

// What happened to one marginalized bearing (tests; tuning.log_marginalized_bearings).
struct MarginalizedBearing {
  int64_t t_ns = 0;
  std::string ap_id;
  double whitened_residual = 0.0;
  double weight = 0.0;     // robust weight frozen into the prior (0: not in the prior)
  bool fixed_ray = false;  // became a fixed-pose ray instead
};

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
  const std::deque<Keyframe>& keyframes() const { return keyframes_; }
  const MarginalPrior& prior() const { return prior_; }
  const std::vector<ApTrack>& aps() const { return aps_; }
  const std::vector<MarginalizedBearing>& marginalized_bearings() const { return marg_log_; }
  const std::vector<std::pair<int64_t, Eigen::Isometry3d>>& marginalized_poses() const {
    return marg_poses_;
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
  int FindOrCreateAp(const std::string& id, int64_t t_ns, InputResult* reject);
  // Empties slot `index` (a buffering AP) for reuse: its bearings in the
  // window and the pending queue go with it (ap_eviction.cc).
  void EvictAp(int index);
  InputResult ProcessBearing(const BearingMeasurement& b, int ap);
  void CreateKeyframe(const OdometrySample& s);
  bool KeyframeDue(const OdometrySample& s) const;
  void AfterKeyframe();
  // Problem construction (smoother_problem.cc).
  void BuildProblem(ceres::Problem* problem);
  std::vector<const RawBearing*> Representatives(const Keyframe& kf, int ap) const;
  // σ of a bearing: its own (or the configured) σ, inflated towards
  // end-fire for ambiguous (linear-array) bearings.
  double BearingSigma(const RawBearing& b, const Eigen::Isometry3d& world_T_array,
                      const ApTrack& ap) const;
  double EndfireFactor(double azimuth_rad, bool ambiguous) const;
  Eigen::Isometry3d WorldTArray(const Keyframe& kf, const RawBearing& b) const;
  void UpdateMaturity();
  // Whether the window is too long with keyframes [first, end): keyframes_[first]
  // then leaves next (the marginalization loop).
  bool WindowTooLong(size_t first) const;
  // Linear arrays: no other point explains the AP's rays nearly as well.
  bool AmbiguityDecided(const ApTrack& ap) const;
  // The parameter block of a key (CHECKs that it exists) and the prior's blocks.
  BlockRef RefFor(const BlockKey& key);
  std::vector<BlockRef> PriorBlocks();
  // Marginalization (smoother_marginalize.cc).
  void MarginalizeOldest();
  // The marginal covariance of each keyframe about to leave the window whose
  // bearings will become fixed-pose rays (tuning.fixed_ray_sigma_from_marginal).
  void ComputeLeavingPoseCovariances();
  // σ of a fixed-pose ray from keyframe kf's bearing b (fixed_ray_sigma.h).
  double FixedRaySigma(const Keyframe& kf, const RawBearing& b, const Eigen::Isometry3d& wa,
                       const ApTrack& ap) const;
  void AddFixedRay(ApTrack* ap, const FixedRay& ray);
  // Drops rays (the older of the closest pair) down to max_rays.
  void ThinFixedRays(ApTrack* ap, int max_rays);
  // APs (smoother_aps.cc).
  void TryInitializeAps();
  std::vector<Ray2> CollectRays(const ApTrack& ap) const;
  // The triangulation's options for this AP (also used by AmbiguityDecided,
  // which must judge with the same σ and margin).
  TriangulationOptions TriangulationOptionsFor(const ApTrack& ap) const;
  // Removes an AP (and its bias) from the marginalization prior by
  // marginalizing it out (its information on the other blocks stays).
  void RemoveApFromPrior(const ApTrack& ap);
  void InitializeAp(ApTrack* ap, const Eigen::Vector2d& xy, double prior_sigma_m, int64_t t_ns);
  void UpdateDormancy(int64_t now_ns);
  void ComputeApCovariances() const;
  // map_T_odom_ from keyframe kf, and the published covariance's reference:
  // kf's covariance (tangent, from the solve; nullopt: unknown) in the body
  // convention and the odometry composed since kf.
  void SetReference(const Keyframe& kf, const std::optional<Matrix6d>& tangent_cov);
  // The bias's prior as a factor (mean and σ from the ApTrack or the options).
  ceres::CostFunction* BiasPrior(const ApTrack& ap) const;
  // The keyframe's vertical prior (factors/vertical_factor.h); nullptr with
  // options.vertical kFree.
  ceres::CostFunction* VerticalPrior(const Keyframe& kf) const;

  EstimatorOptions options_;
  EstimatorTuning tuning_;
  std::unique_ptr<ceres::Manifold> pose_manifold_;
  std::unique_ptr<ceres::LossFunction> loss_;

  OdometryBuffer odometry_;
  std::deque<Keyframe> keyframes_;
  std::deque<Pending> pending_;
  int64_t next_keyframe_id_ = 0;
  int64_t anchor_keyframe_id_ = -1;  // anchor factor active while this keyframe is in the window
  Eigen::Isometry3d anchor_pose_ = Eigen::Isometry3d::Identity();
  MarginalPrior prior_;
  std::vector<ApTrack> aps_;
  std::map<std::string, int> ap_index_;
  uint64_t bearings_heard_ = 0;  // bearings that found an AP slot (ApTrack::heard_seq)
  std::vector<MarginalizedBearing> marg_log_;
  std::vector<std::pair<int64_t, Eigen::Isometry3d>> marg_poses_;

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
  struct InternalStats : EstimatorStats {
    uint64_t aps_demoted = 0;
    uint64_t aps_relocated = 0;
  };
  InternalStats stats_;
  mutable bool ap_cov_valid_ = false;
};

}  // namespace viwid::est
