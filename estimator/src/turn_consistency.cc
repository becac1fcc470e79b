#include "viwid/estimator/turn_consistency.h"

#include <algorithm>
#include <cmath>

namespace viwid::est {
namespace {

constexpr double kTurnPi = 3.14159265358979323846;
constexpr size_t kMaxRecentPerAp = 512;  // ~50 s of bearings at 10 Hz: never reached in 4 s
// Odometry kept: 10 s at 800 Hz. A cap besides the time horizon, so a
// stream of samples nanoseconds apart cannot grow the history without bound.
constexpr size_t kMaxOdometryPoints = 8192;

// t1 - t0 in seconds without integer overflow (the core does not rely on the
// daemon's timestamp checks).
double SecondsBetween(int64_t t0, int64_t t1) {
  return (static_cast<double>(t1) - static_cast<double>(t0)) * 1e-9;
}

double WrapTurnAngle(double a) {
  double r = std::remainder(a, 2.0 * kTurnPi);
  if (r <= -kTurnPi) r += 2.0 * kTurnPi;
  return r;
}

double MedianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

// Heading of the body's x axis in the odometry frame's horizontal plane.
double YawOf(const Eigen::Isometry3d& odom_T_body) {
  const Eigen::Matrix3d r = odom_T_body.linear();
  return std::atan2(r(1, 0), r(0, 0));
}

}  // namespace

const char* ToString(TurnVerdict v) {
  switch (v) {
    case TurnVerdict::kNotEnoughTurns: return "not_enough_turns";
    case TurnVerdict::kConsistent: return "consistent";
    case TurnVerdict::kMovesWithYaw: return "moves_with_yaw";
    case TurnVerdict::kWrongAmount: return "wrong_amount";
    case TurnVerdict::kInconsistent: return "inconsistent";
  }
  return "unknown";
}

const char* LikelyCause(TurnVerdict v) {
  switch (v) {
    case TurnVerdict::kMovesWithYaw:
      return "bearings turn WITH the robot instead of against it: the antenna order is "
             "mirrored (e.g. listed clockwise), the array is mounted upside down without "
             "array.mount_roll_rad, or the CSI's phase sign is flipped (conjugated CSI)";
    case TurnVerdict::kWrongAmount:
      return "bearings turn the right way by the wrong angle: the array's spacing or size "
             "in the configuration does not match the hardware, or its antenna order is "
             "wrong (run `viwid calibrate --detect-layout`)";
    case TurnVerdict::kInconsistent:
      return "bearings do not follow the robot's turns: the antenna order of array.layout "
             "does not match the CSI's rows (run `viwid calibrate --detect-layout` on a "
             "capture with known bearings), or the bearings are not from this array";
    default: return "";
  }
}

TurnConsistency::TurnConsistency(TurnConsistencyOptions options, const Eigen::Matrix3d& body_R_array)
    : options_(options), body_R_array_(body_R_array) {}

void TurnConsistency::AddOdometry(const OdometrySample& s) {
  if (!s.odom_T_body.matrix().allFinite()) return;
  if (!odometry_.empty() && s.t_ns <= odometry_.back().t_ns) return;
  double yaw = YawOf(s.odom_T_body);
  if (!odometry_.empty()) {
    // Unwrapped: a turn through +-180 deg is a turn, not a jump.
    yaw = odometry_.back().yaw + WrapTurnAngle(yaw - odometry_.back().yaw);
  }
  odometry_.push_back({s.t_ns, yaw, s.odom_T_body.translation().head<2>()});
  // Bearings arrive up to the reorder lateness after their odometry, and each
  // is compared with bearings up to max_turn_s older: twice that is enough.
  const double keep_s = 2.0 * options_.max_turn_s + 2.0;
  while (odometry_.size() > 2 && (SecondsBetween(odometry_.front().t_ns, s.t_ns) > keep_s ||
                                  odometry_.size() > kMaxOdometryPoints)) {
    odometry_.pop_front();
  }
}

bool TurnConsistency::StateAt(int64_t t, double* yaw, Eigen::Vector2d* xy) const {
  if (odometry_.empty() || t < odometry_.front().t_ns || t > odometry_.back().t_ns) return false;
  auto hi = std::lower_bound(odometry_.begin(), odometry_.end(), t,
                             [](const OdomPoint& p, int64_t v) { return p.t_ns < v; });
  if (hi->t_ns == t || hi == odometry_.begin()) {
    *yaw = hi->yaw;
    *xy = hi->xy;
    return true;
  }
  const OdomPoint& a = *(hi - 1);
  const double f = SecondsBetween(a.t_ns, t) / SecondsBetween(a.t_ns, hi->t_ns);
  *yaw = a.yaw + f * (hi->yaw - a.yaw);
  *xy = a.xy + f * (hi->xy - a.xy);
  return true;
}

void TurnConsistency::AddBearing(const BearingMeasurement& b) {
  if (b.front_back_ambiguous) {
    ++ambiguous_skipped_;
    return;
  }
  if (!std::isfinite(b.azimuth_rad)) return;
  double yaw = 0.0;
  Eigen::Vector2d xy;
  if (!StateAt(b.t_ns, &yaw, &xy)) return;
  const Eigen::Vector3d dir =
      body_R_array_ * Eigen::Vector3d(std::cos(b.azimuth_rad), std::sin(b.azimuth_rad), 0.0);
  const double az = std::atan2(dir.y(), dir.x());

  auto it = aps_.find(b.ap_id);
  if (it == aps_.end()) {
    if (aps_.size() >= options_.max_aps) {
      auto oldest = std::min_element(aps_.begin(), aps_.end(), [](const auto& x, const auto& y) {
        return x.second.last_t_ns < y.second.last_t_ns;
      });
      aps_.erase(oldest);
    }
    it = aps_.emplace(b.ap_id, ApTrack{}).first;
  }
  ApTrack& ap = it->second;
  ap.last_t_ns = b.t_ns;
  while (!ap.recent.empty() &&
         (SecondsBetween(ap.recent.front().t_ns, b.t_ns) > options_.max_turn_s ||
          ap.recent.front().t_ns > b.t_ns)) {
    ap.recent.pop_front();
  }
  // The largest usable turn since an earlier bearing of this AP.
  const Seen* from = nullptr;
  for (const Seen& s : ap.recent) {
    const double turn = std::abs(yaw - s.yaw);
    if (turn < options_.min_turn_rad || turn > options_.max_turn_rad) continue;
    if ((xy - s.xy).norm() > options_.max_translation_m) continue;
    if (!from || turn > std::abs(yaw - from->yaw)) from = &s;
  }
  if (from) {
    ap.turns.push_back({WrapTurnAngle(az - from->azimuth_body), yaw - from->yaw});
    ++turns_seen_;
    while (ap.turns.size() > options_.max_turns_per_ap) ap.turns.pop_front();
    // The next turn starts here: turns do not share bearings.
    ap.recent.clear();
  }
  ap.recent.push_back({b.t_ns, az, yaw, xy});
  while (ap.recent.size() > kMaxRecentPerAp) ap.recent.pop_front();
}

TurnConsistencyFigures TurnConsistency::Figures(const std::vector<Turn>& turns,
                                                int min_turns) const {
  TurnConsistencyFigures f;
  f.turns = static_cast<int>(turns.size());
  if (turns.empty()) return f;
  std::vector<double> ratios, residuals;
  int agree = 0;
  for (const Turn& t : turns) {
    ratios.push_back(t.bearing_change / -t.yaw_change);
    const double residual = std::abs(WrapTurnAngle(t.bearing_change + t.yaw_change));
    residuals.push_back(residual);
    if (residual <= options_.agree_fraction_of_turn * std::abs(t.yaw_change)) ++agree;
  }
  f.median_ratio = MedianOf(ratios);
  f.median_residual_rad = MedianOf(residuals);
  f.agreeing = agree / static_cast<double>(turns.size());
  if (f.turns < min_turns) return f;
  // The verdict rests on the median ratio alone: real bearings are noisy
  // (DESIGN §6: median 7-8 deg, a heavy tail), so many single turns
  // disagree even on a right array, but their median ratio stays near 1; a
  // scrambled order gives a ratio near 0, a mirror near -1.
  const double tol = options_.ratio_tolerance;
  if (std::abs(f.median_ratio - 1.0) <= tol) {
    f.verdict = TurnVerdict::kConsistent;
  } else if (std::abs(f.median_ratio + 1.0) <= tol) {
    f.verdict = TurnVerdict::kMovesWithYaw;
  } else if (f.median_ratio >= 0.3) {
    f.verdict = TurnVerdict::kWrongAmount;
  } else {
    f.verdict = TurnVerdict::kInconsistent;
  }
  return f;
}

TurnConsistencyReport TurnConsistency::Report() const {
  TurnConsistencyReport r;
  r.ambiguous_bearings_skipped = ambiguous_skipped_;
  std::vector<Turn> all;
  for (const auto& [id, ap] : aps_) {
    std::vector<Turn> turns(ap.turns.begin(), ap.turns.end());
    all.insert(all.end(), turns.begin(), turns.end());
    if (turns.empty()) continue;
    TurnConsistencyFigures f = Figures(turns, options_.min_turns);
    f.ap_id = id;
    r.aps.push_back(std::move(f));
  }
  r.overall = Figures(all, options_.min_turns_overall);
  return r;
}

void TurnConsistency::Reset() {
  odometry_.clear();
  aps_.clear();
}

}  // namespace viwid::est
