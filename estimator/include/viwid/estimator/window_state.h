// The plain data the smoother's parts share (fuse keeps its Graph apart from
// the models and the optimizer in the same way): a bearing as attached to its
// keyframe, a keyframe, an AP's track, the record of a marginalized bearing,
// and the Window — the keyframes, the marginalization prior and the gauge
// anchor. No behaviour here: the window policy (window_policy.h), the AP life
// cycle (ap_life_cycle.h), the problem builder (problem_builder.h) and the
// marginalization (window_marginalization.h) each do one job on this data,
// and the Smoother (smoother.h) coordinates them.
//
// Life of a bearing: Smoother::AddBearing → pending until odometry covers its
// time → attached to the keyframe at or before its time with the odometry
// increment to its time (k_T_array) → [AP buffering: kept for initialization
// | AP active and mature: gated against the prediction] → in the problem as
// one representative per AP per keyframe (circular medoid) → when its keyframe
// is marginalized: into the prior (AP mature, inlier) or a fixed-pose ray (AP
// immature or not yet initialized) or dropped (outlier).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "viwid/estimator/ap_initializer.h"
#include "viwid/estimator/estimator.h"
#include "viwid/estimator/factors/fixed_ray_factor.h"
#include "viwid/estimator/marginalization.h"
#include "viwid/estimator/pose.h"
#include "viwid/estimator/prior_place_history.h"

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
  // Its tangent marginal from the solve at which it was the newest keyframe
  // (the published pose's, free): what its fixed rays' shared pose error is
  // taken from (fixed_ray_information.h).
  std::optional<Matrix6d> covariance_when_newest;
  std::vector<RawBearing> bearings;  // all APs, arrival order
  // Representatives (indices into bearings) per AP, computed on demand and
  // dropped when a bearing is added (window_factors.h, Representatives).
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
  // Where its bearings entered the prior lately (repeats count less).
  PriorPlaceHistory prior_places;
  RssiPeakTracker rssi;
  // Triangulation candidate awaiting confirmation (ApLifeCycle::TryInitialize).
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
  // Arrival order of the AP's newest bearing (ApLifeCycle::MarkHeard): the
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

// The fixed-lag window: what the problem is built from besides the APs (the
// AP table is the ApLifeCycle's). Owned by the Smoother; the parts get it
// passed explicitly.
struct Window {
  std::deque<Keyframe> keyframes;  // oldest first
  // Everything marginalized so far, over poses in the window, APs and biases.
  MarginalPrior prior;
  // The gauge: a pose prior on this keyframe while it is in the window (−1:
  // none, the gauge is carried in the prior).
  int64_t anchor_keyframe_id = -1;
  Eigen::Isometry3d anchor_pose = Eigen::Isometry3d::Identity();
};

}  // namespace viwid::est
