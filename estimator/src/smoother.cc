// Smoother (smoother.h): input handling and the gate, keyframes, the order
// in which the parts run after a keyframe, the published pose, statistics.
#include "viwid/estimator/smoother.h"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "viwid/estimator/factors/bearing_factor.h"
#include "viwid/estimator/factors/bearing_model.h"
#include "viwid/estimator/factors/odometry_factor.h"
#include "viwid/estimator/pose_covariance.h"

namespace viwid::est {
namespace {

bool IsValidIsometry(const Eigen::Isometry3d& T) {
  if (!T.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = T.linear();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         std::abs(R.determinant() - 1.0) < 1e-6;
}

std::unique_ptr<ceres::LossFunction> MakeLoss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::kHuber:
      return std::make_unique<ceres::HuberLoss>(scale);
    case RobustLoss::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(scale);
    case RobustLoss::kTrivial:
      break;
  }
  return nullptr;
}

}  // namespace

Smoother::Smoother(const EstimatorOptions& options, const EstimatorTuning& tuning)
    : options_(options),
      tuning_(tuning),
      pose_manifold_(MakePoseManifold()),
      loss_(MakeLoss(options.loss, options.loss_scale)) {}

Smoother::~Smoother() = default;

void Smoother::CreateKeyframe(const OdometrySample& s) {
  Keyframe kf;
  kf.id = next_keyframe_id_++;
  kf.t_ns = s.t_ns;
  kf.odom_T_body = s.odom_T_body;
  if (window_.keyframes.empty()) {
    // Gauge: the world frame is the odometry frame at the first pose.
    kf.x = ToPoseBlock(s.odom_T_body);
    if (window_.prior.empty()) {
      window_.anchor_keyframe_id = kf.id;
      window_.anchor_pose = s.odom_T_body;
    }
  } else {
    const Keyframe& prev = window_.keyframes.back();
    std::optional<RelativeMotion> m = odometry_.Compose(prev.t_ns, s.t_ns, options_);
    CHECK(m.has_value()) << "odometry buffer does not cover the keyframe interval";
    kf.has_prev = true;
    if (options_.vertical == VerticalModel::kGround) {
      // The body moves in its own x-y plane: the odometry's motion along the
      // body z is its drift, not motion (vertical_factor.h, tuning.h).
      m->i_T_j.translation().z() = 0.0;
      m->covariance.row(2).setZero();
      m->covariance.col(2).setZero();
      m->covariance(2, 2) = tuning_.ground_body_z_sigma_m * tuning_.ground_body_z_sigma_m;
    }
    kf.prev_T_this = m->i_T_j;
    kf.sqrt_info = SqrtInformation(m->covariance);
    kf.x = ToPoseBlock(ToIsometry(prev.x) * m->i_T_j);
  }
  window_.keyframes.push_back(std::move(kf));
}

PoseOutput Smoother::AddOdometry(const OdometrySample& sample, InputResult* result) {
  InputResult res = InputResult::kAccepted;
  if (!IsValidIsometry(sample.odom_T_body) ||
      (sample.increment_covariance && !sample.increment_covariance->allFinite())) {
    res = InputResult::kRejectedInvalid;
  } else if (!odometry_.empty() && sample.t_ns <= last_odometry_ns_) {
    res = InputResult::kRejectedOutOfOrder;
  }
  if (result != nullptr) *result = res;
  if (res != InputResult::kAccepted) {
    PoseOutput out = CorrectedPose(sample);
    out.covariance.reset();  // not a sample of the odometry composed: unknown
    return out;
  }

  odometry_.Add(sample);
  last_odometry_ns_ = sample.t_ns;
  if (window_.keyframes.empty()) {
    CreateKeyframe(sample);
    SetReference(window_.keyframes.back(), std::nullopt);  // no solve yet: covariance unknown
  } else if (since_reference_) {
    since_reference_->Add(sample);
  }
  // Bearings whose time is now covered by odometry.
  while (!pending_.empty() && pending_.front().b.t_ns <= sample.t_ns) {
    const Pending p = pending_.front();
    pending_.pop_front();
    ProcessBearing(p.b, p.ap);
  }
  if (policy_.KeyframeDue(window_.keyframes.back(), sample)) {
    CreateKeyframe(sample);
    AfterKeyframe();
  }
  return CorrectedPose(sample);
}

void Smoother::AfterKeyframe() {
  if (options_.batch && window_.keyframes.size() > 200 &&
      window_.keyframes.back().id % std::max(1, tuning_.batch_solve_every_keyframes) != 0) {
    return;
  }
  aps_.TryInitialize(&window_);
  Solve();
  aps_.UpdateMaturity(&window_);
  if (!options_.batch) {
    marginalizer_.ComputeLeavingPoseCovariances(&window_, &aps_.tracks(), policy_, builder_);
    while (policy_.WindowTooLong(window_.keyframes, 0)) MarginalizeOldest();
    aps_.UpdateDormancy(window_.keyframes.back().t_ns, &window_);
  }
  const Keyframe& kf = window_.keyframes.back();
  SetReference(kf, solved_newest_id_ == kf.id ? solved_newest_cov_ : std::nullopt);
}

void Smoother::MarginalizeOldest() {
  if (!marginalizer_.MarginalizeOldest(&window_, &aps_.tracks())) ++stats_.solve_failures;
  odometry_.TrimBefore(window_.keyframes.front().t_ns);
  ++stats_.keyframes_marginalized;
}

void Smoother::SetReference(const Keyframe& kf, const std::optional<Matrix6d>& tangent_cov) {
  map_T_odom_ = ToIsometry(kf.x) * kf.odom_T_body.inverse();
  // The vertical prior makes the correction x, y, yaw (and z, but for
  // kFollowOdometry) up to its soft σ; publish exactly that, so that a level
  // odometry gives a level published pose. The keyframe's own position is
  // kept.
  if (options_.vertical != VerticalModel::kFree) {
    map_T_odom_.linear() = Eigen::AngleAxisd(Yaw(map_T_odom_.linear()), Eigen::Vector3d::UnitZ())
                               .toRotationMatrix();
    Eigen::Vector3d t =
        ToIsometry(kf.x).translation() - map_T_odom_.linear() * kf.odom_T_body.translation();
    if (options_.vertical == VerticalModel::kFollowOdometry) t.z() = 0.0;
    map_T_odom_.translation() = t;
  }
  reference_cov_.reset();
  if (tangent_cov) {
    const Matrix6d J = TangentToBodyJacobian(kf.x.data());
    reference_cov_ = UsableCovariance(J * (*tangent_cov) * J.transpose());
  }
  // The odometry since kf is composed only for the covariance: with it off,
  // nothing runs per sample.
  since_reference_.reset();
  if (!options_.pose_covariance) return;
  OdometrySample start;
  start.t_ns = kf.t_ns;
  start.odom_T_body = kf.odom_T_body;
  since_reference_.emplace(start, options_);
}

int Smoother::FindOrCreateAp(const std::string& id, int64_t t_ns, InputResult* reject) {
  bool evicted = false;
  const int index = aps_.FindOrCreate(id, t_ns, &window_, reject, &evicted);
  if (evicted) {
    // The slot is reused by the new AP: none of the evicted one's pending
    // bearings may stay attached to it.
    pending_.erase(std::remove_if(pending_.begin(), pending_.end(),
                                  [&](const Pending& p) { return p.ap == index; }),
                   pending_.end());
  }
  return index;
}

InputResult Smoother::AddBearing(const BearingMeasurement& b) {
  if (b.ap_id.empty() || b.ap_id.size() > 256 || !std::isfinite(b.azimuth_rad) ||
      std::abs(b.azimuth_rad) > 4.0 * M_PI || !std::isfinite(b.sigma_rad) || b.sigma_rad < 0.0 ||
      b.sigma_rad > M_PI || !std::isfinite(b.rssi_dbm)) {
    return InputResult::kRejectedInvalid;
  }
  if (b.rssi_dbm != 0.0 && b.rssi_dbm < options_.min_rssi_dbm) return InputResult::kRejectedLowRssi;
  if (window_.keyframes.empty()) return InputResult::kRejectedNoOdometry;
  if (b.t_ns < window_.keyframes.front().t_ns) {
    return stats_.keyframes_marginalized == 0 && window_.prior.empty()
               ? InputResult::kRejectedNoOdometry
               : InputResult::kRejectedOutOfOrder;
  }
  InputResult reject = InputResult::kAccepted;
  const int ap = FindOrCreateAp(b.ap_id, b.t_ns, &reject);
  if (ap < 0) return reject;
  aps_.MarkHeard(ap);
  BearingMeasurement m = b;
  m.azimuth_rad = WrapAngle(b.azimuth_rad);
  if (m.t_ns > last_odometry_ns_) {
    if (static_cast<int>(pending_.size()) >= tuning_.max_pending_bearings) {
      return InputResult::kRejectedNoOdometry;
    }
    pending_.push_back({m, ap});
    return InputResult::kBuffered;
  }
  return ProcessBearing(m, ap);
}

InputResult Smoother::ProcessBearing(const BearingMeasurement& b, int ap_index) {
  if (window_.keyframes.empty() || b.t_ns < window_.keyframes.front().t_ns)
    return InputResult::kRejectedOutOfOrder;
  auto it = std::upper_bound(window_.keyframes.begin(), window_.keyframes.end(), b.t_ns,
                             [](int64_t t, const Keyframe& k) { return t < k.t_ns; });
  Keyframe& kf = *(it - 1);
  const std::optional<Eigen::Isometry3d> odom_T_body = odometry_.PoseAt(b.t_ns);
  if (!odom_T_body) return InputResult::kRejectedOutOfOrder;
  RawBearing rb;
  rb.t_ns = b.t_ns;
  rb.ap = ap_index;
  // A linear array's report stands for both halves (z and π − z): folded to
  // the front it is the cone angle the model predicts, and the AP's bias
  // then acts on it alike whichever half it came in (the max-mixture's
  // mirror branch flipped the bias's sign). Exact for front-half reports.
  rb.azimuth_rad = b.front_back_ambiguous ? FoldToFront(b.azimuth_rad) : b.azimuth_rad;
  rb.sigma_rad = b.sigma_rad > 0.0 ? b.sigma_rad : options_.bearing_sigma_rad;
  rb.ambiguous = b.front_back_ambiguous;
  rb.k_T_array = kf.odom_T_body.inverse() * (*odom_T_body) * options_.body_T_array;

  ApTrack& ap = aps_.tracks()[ap_index];
  ap.last_seen_ns = std::max(ap.last_seen_ns, b.t_ns);
  const Eigen::Isometry3d world_T_array = ToIsometry(kf.x) * rb.k_T_array;
  if (ap.state == ApState::kDormant) {
    ap.state = ApState::kActive;  // back from the persistent map (map_prior set)
  }
  if (aps_.InitializesFromRssi(ap) && b.rssi_dbm != 0.0) {
    const Eigen::Isometry3d world_T_body = ToIsometry(kf.x) * kf.odom_T_body.inverse() * (*odom_T_body);
    aps_.AddRssiSample(&ap, b.t_ns, b.rssi_dbm, world_T_body.translation());
  }
  if (ap.state == ApState::kActive && ap.mature && options_.gate_rad < M_PI) {
    const Eigen::Vector3d x(ap.x[0], ap.x[1], ap.x[2]);
    const double range =
        std::max((x - world_T_array.translation()).head<2>().norm(), 0.3);
    // The prediction's σ: the AP's and the pose's (the newest keyframe's
    // marginal from the last solve) position over the range, and the pose's
    // heading — so that once the pose is uncertain (a long dead reckoning,
    // a stretch without APs) the bearings that would correct it are not refused.
    double pos_var = ap.ray_sigma_m * ap.ray_sigma_m, yaw_sigma = 0.0;
    if (solved_newest_cov_) {
      pos_var += (*solved_newest_cov_)(0, 0) + (*solved_newest_cov_)(1, 1);
      yaw_sigma = 2.0 * std::sqrt(std::max((*solved_newest_cov_)(5, 5), 0.0));  // half-angle tangent
    }
    const double sigma_pred = std::min(std::sqrt(pos_var) / range + yaw_sigma, 1.0);
    const double r = BearingResidual(world_T_array, x, rb.azimuth_rad - ap.bias, rb.ambiguous);
    if (std::abs(r) > options_.gate_rad + tuning_.gate_prediction_sigmas * sigma_pred) {
      ++stats_.bearings_gated;
      ++ap.bearings_gated;
      return InputResult::kRejectedGated;
    }
  }
  ++ap.observations;
  kf.bearings.push_back(rb);
  kf.representatives_valid = false;
  if (ap.state == ApState::kBuffering) return InputResult::kBuffered;
  ++stats_.bearings_accepted;
  return InputResult::kAccepted;
}

PoseOutput Smoother::CorrectedPose(const OdometrySample& sample) const {
  PoseOutput out;
  out.t_ns = sample.t_ns;
  out.map_T_odom = map_T_odom_;
  out.map_T_body = map_T_odom_ * sample.odom_T_body;
  out.initialized = !window_.keyframes.empty();
  // The reference keyframe's covariance carried along the odometry since it
  // to this sample: the newest sample added (AddOdometry's answer) or one
  // after it (the daemon publishes before adding); older ones: unknown.
  if (reference_cov_ && since_reference_ && IsValidIsometry(sample.odom_T_body) &&
      sample.t_ns >= since_reference_->last_ns()) {
    if (sample.t_ns == since_reference_->last_ns()) {
      out.covariance = PublishedPoseCovariance(*reference_cov_, since_reference_->Result());
    } else {
      IncrementComposer c = *since_reference_;
      c.Add(sample);
      out.covariance = PublishedPoseCovariance(*reference_cov_, c.Result());
    }
  }
  out.degraded = degraded_;
  const uint32_t active = aps_.NumActive();
  out.num_aps = active;
  out.wifi_corrected = active > 0;
  return out;
}

std::vector<std::pair<int64_t, Eigen::Isometry3d>> Smoother::WindowPoses() const {
  std::vector<std::pair<int64_t, Eigen::Isometry3d>> out;
  out.reserve(window_.keyframes.size());
  for (const Keyframe& kf : window_.keyframes) out.emplace_back(kf.t_ns, ToIsometry(kf.x));
  return out;
}

EstimatorStats Smoother::Stats() const {
  EstimatorStats s = stats_;
  s.window_keyframes = static_cast<uint32_t>(window_.keyframes.size());
  s.window_span_s = window_.keyframes.empty()
                        ? 0.0
                        : 1e-9 * static_cast<double>(window_.keyframes.back().t_ns -
                                                     window_.keyframes.front().t_ns);
  s.num_aps = static_cast<uint32_t>(aps_.tracks().size());
  s.num_aps_active = aps_.NumActive();
  s.aps_evicted = aps_.evicted();
  s.prior_dimension = static_cast<uint32_t>(window_.prior.A.rows());
  return s;
}

void Smoother::Reset(bool keep_map) {
  if (keep_map) ComputeApCovariances();
  window_.keyframes.clear();
  pending_.clear();
  odometry_.Clear();
  window_.prior = MarginalPrior();
  window_.anchor_keyframe_id = -1;
  map_T_odom_ = Eigen::Isometry3d::Identity();
  solved_newest_cov_.reset();
  solved_newest_id_ = -1;
  reference_cov_.reset();
  since_reference_.reset();
  last_odometry_ns_ = 0;
  degraded_ = false;
  marginalizer_.ClearLogs();
  aps_.Reset(keep_map);
}

bool Smoother::WithWindowCovariance(
    const std::vector<const double*>& blocks,
    const std::function<void(const ceres::Covariance&)>& read) const {
  // ceres::Covariance only evaluates the problem; the const_cast lets it see
  // the parameter memory, nothing is modified.
  Smoother* self = const_cast<Smoother*>(this);
  return builder_.WithCovariance(&self->window_, &self->aps_.tracks(), blocks, read);
}

void Smoother::ComputeApCovariances() const {
  if (aps_.covariances_current() || window_.keyframes.empty()) return;
  // Current even when the covariance cannot be computed (rank deficient):
  // the last values stay until the next change.
  ApLifeCycle& aps = const_cast<Smoother*>(this)->aps_;
  aps.MarkCovariancesCurrent();
  WithWindowCovariance(aps.CovarianceBlocks(), [&](const ceres::Covariance& covariance) {
    aps.ReadCovariances(covariance);
  });
}

std::vector<ApEstimate> Smoother::ApMap() const {
  ComputeApCovariances();
  return aps_.Map();
}

void Smoother::LoadApMap(const std::vector<ApEstimate>& aps) {
  for (const ApEstimate& e : aps) {
    if (e.ap_id.empty() || !e.position.allFinite() || !e.covariance.allFinite()) continue;
    InputResult reject = InputResult::kAccepted;
    const int idx = FindOrCreateAp(e.ap_id, e.first_seen_ns, &reject);
    if (idx < 0) continue;
    aps_.LoadMapEntry(idx, e);
  }
  aps_.InvalidateCovariances();
}

void Smoother::Solve(int max_iterations) {
  if (window_.keyframes.empty()) return;
  const auto t0 = std::chrono::steady_clock::now();
  const SolveReport report = builder_.Solve(&window_, &aps_.tracks(), max_iterations);
  if (!report.ok) {
    ++stats_.solve_failures;
    degraded_ = true;
  } else {
    degraded_ = false;
  }
  ++stats_.solves;
  stats_.last_solve_iterations = report.iterations;
  stats_.num_parameter_blocks = report.parameter_blocks;
  stats_.num_residual_blocks = report.residual_blocks;
  stats_.last_solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  aps_.InvalidateCovariances();
  solved_newest_id_ = window_.keyframes.back().id;
  solved_newest_cov_ = report.newest_covariance;
  window_.keyframes.back().covariance_when_newest = report.newest_covariance;
  if (report.covariance_unavailable) ++stats_.pose_covariance_unavailable;
}

}  // namespace viwid::est
