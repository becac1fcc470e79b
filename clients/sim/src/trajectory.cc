// Trajectory evaluation and construction from waypoints: straight runs with
// trapezoidal speed, circular fillets at moderate corners, stop-and-rotate at
// sharp ones. Poses are analytic in time, so truth exists at any instant.
#include "viwid/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "viwid/sim/rng.h"
#include "viwid/sim/scenario.h"

namespace viwid::sim {
namespace {

// Trapezoidal profile over a distance L: v_in -> v_peak (accel a) -> cruise ->
// v_out. Also used for in-place rotations (angle instead of distance).
struct Trapezoid {
  double L, v_in, v_peak, v_out, a;
  double t1() const { return a > 0 ? (v_peak - v_in) / a : 0.0; }
  double t3() const { return a > 0 ? (v_peak - v_out) / a : 0.0; }
  double d1() const { return a > 0 ? (v_peak * v_peak - v_in * v_in) / (2 * a) : 0.0; }
  double d3() const { return a > 0 ? (v_peak * v_peak - v_out * v_out) / (2 * a) : 0.0; }
  double t2() const { return std::max(0.0, L - d1() - d3()) / v_peak; }
  double Duration() const { return t1() + t2() + t3(); }
  double Distance(double t) const {
    if (t <= 0) return 0.0;
    if (t < t1()) return v_in * t + 0.5 * a * t * t;
    t -= t1();
    if (t < t2()) return d1() + v_peak * t;
    t -= t2();
    const double t3v = t3();
    if (t < t3v) return d1() + v_peak * t2() + v_peak * t - 0.5 * a * t * t;
    return L;
  }
};

// Highest peak speed the distance allows, capped at v_max.
double PeakSpeed(double L, double v_in, double v_out, double v_max, double a) {
  const double reachable = std::sqrt(std::max(0.0, a * L + 0.5 * (v_in * v_in + v_out * v_out)));
  return std::max({std::min(v_max, reachable), v_in, v_out});
}

Trapezoid ProfileOf(const TrajectorySegment& s) {
  if (s.kind == TrajectorySegment::Kind::kRotate) {
    const double L = std::abs(s.angle_rad);
    return {L, 0.0, PeakSpeed(L, 0.0, 0.0, s.rate, s.accel), 0.0, s.accel};
  }
  return {s.length_m, s.v_in, s.v_peak, s.v_out, s.accel};
}

double Heading(const Eigen::Vector2d& d) { return std::atan2(d.y(), d.x()); }

}  // namespace

Trajectory::Trajectory(int64_t start_time_ns, std::vector<TrajectorySegment> segments)
    : start_time_ns_(start_time_ns), segments_(std::move(segments)) {}

double Trajectory::duration_s() const {
  if (segments_.empty()) return 0.0;
  return segments_.back().t0_s + segments_.back().duration_s;
}

double Trajectory::length_m() const {
  double len = 0.0;
  for (const auto& s : segments_) {
    if (s.kind == TrajectorySegment::Kind::kStraight) len += s.length_m;
    if (s.kind == TrajectorySegment::Kind::kArc) len += s.radius_m * std::abs(s.angle_rad);
  }
  return len;
}

Eigen::Vector3d Trajectory::StateAt(int64_t t_ns) const {
  if (segments_.empty()) return Eigen::Vector3d::Zero();
  const double t = std::clamp(static_cast<double>(t_ns - start_time_ns_) * 1e-9, 0.0, duration_s());
  // Last segment starting at or before t.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double v, const TrajectorySegment& s) { return v < s.t0_s; });
  const TrajectorySegment& s = (it == segments_.begin()) ? segments_.front() : *(it - 1);
  const double tau = std::clamp(t - s.t0_s, 0.0, s.duration_s);
  switch (s.kind) {
    case TrajectorySegment::Kind::kStraight: {
      const double d = ProfileOf(s).Distance(tau);
      return {s.start.x() + d * std::cos(s.yaw0), s.start.y() + d * std::sin(s.yaw0), s.yaw0};
    }
    case TrajectorySegment::Kind::kArc: {
      const double sign = s.angle_rad >= 0 ? 1.0 : -1.0;
      const double R = s.radius_m;
      const double yaw = s.yaw0 + sign * (s.v_peak / R) * tau;
      const Eigen::Vector2d c =
          s.start + sign * R * Eigen::Vector2d(-std::sin(s.yaw0), std::cos(s.yaw0));
      const Eigen::Vector2d p = c + sign * R * Eigen::Vector2d(std::sin(yaw), -std::cos(yaw));
      return {p.x(), p.y(), yaw};
    }
    case TrajectorySegment::Kind::kRotate: {
      const double sign = s.angle_rad >= 0 ? 1.0 : -1.0;
      return {s.start.x(), s.start.y(), s.yaw0 + sign * ProfileOf(s).Distance(tau)};
    }
    case TrajectorySegment::Kind::kPause:
      break;
  }
  return {s.start.x(), s.start.y(), s.yaw0};
}

Eigen::Isometry3d Trajectory::PoseAt(int64_t t_ns) const {
  const Eigen::Vector3d st = StateAt(t_ns);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(st.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(st.x(), st.y(), 0.0);
  return T;
}

Trajectory BuildTrajectory(const std::vector<Eigen::Vector2d>& waypoints_in, const PathSpec& spec,
                           int64_t start_time_ns, uint64_t seed) {
  if (!(spec.speed_mps > 0) || !(spec.accel_mps2 > 0) || !(spec.yaw_rate_radps > 0) ||
      !(spec.turn_radius_m > 0) || !(spec.pause_s >= 0)) {
    throw std::invalid_argument("path: speed, accel, yaw rate and turn radius must be > 0");
  }
  std::vector<Eigen::Vector2d> w;
  for (const auto& p : waypoints_in) {
    if (w.empty() || (p - w.back()).norm() > 1e-6) w.push_back(p);
  }
  if (w.size() < 2) throw std::invalid_argument("path: needs two distinct waypoints");
  const size_t n = w.size();
  const double v = spec.speed_mps, a = spec.accel_mps2;
  // Arcs may turn at most 1 rad/s: radius >= v / 1 rad/s.
  const double r_min = std::max(0.2, v / 1.0);
  const double ramp = v * v / (2 * a);

  enum class Corner { kStop, kArc, kStraightOn };
  std::vector<Corner> corner(n, Corner::kStop);
  std::vector<double> phi(n, 0.0), radius(n, 0.0), td(n, 0.0);
  std::vector<bool> spin(n, false), pause(n, false);
  std::vector<double> len(n - 1);
  std::vector<Eigen::Vector2d> dir(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) {
    len[i] = (w[i + 1] - w[i]).norm();
    dir[i] = (w[i + 1] - w[i]) / len[i];
  }
  Rng rng(seed);
  for (size_t i = 1; i + 1 < n; ++i) {
    // Two draws per waypoint, always, so a longer waypoint list keeps the
    // decisions of its prefix.
    spin[i] = rng.Bernoulli(spec.spin_probability);
    pause[i] = rng.Bernoulli(spec.pause_probability);
    phi[i] = std::atan2(dir[i - 1].x() * dir[i].y() - dir[i - 1].y() * dir[i].x(),
                        dir[i - 1].dot(dir[i]));
    if (spin[i] || pause[i] || std::abs(phi[i]) > spec.in_place_turn_above_rad) continue;
    if (std::abs(phi[i]) < 1e-6) {
      corner[i] = Corner::kStraightOn;
      continue;
    }
    const double tan_half = std::tan(0.5 * std::abs(phi[i]));
    const double r =
        std::min({spec.turn_radius_m, 0.5 * len[i - 1] / tan_half, 0.5 * len[i] / tan_half});
    if (r < r_min) continue;
    corner[i] = Corner::kArc;
    radius[i] = r;
    td[i] = r * tan_half;
  }
  auto moving = [&](size_t i) { return corner[i] != Corner::kStop; };
  // A straight between a stop and a moving corner must be long enough to
  // reach cruise speed; otherwise the moving corner becomes a stop too.
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t i = 0; i + 1 < n; ++i) {
      if (moving(i) == moving(i + 1)) continue;
      if (len[i] - td[i] - td[i + 1] >= ramp) continue;
      const size_t k = moving(i) ? i : i + 1;
      corner[k] = Corner::kStop;
      td[k] = 0.0;
      changed = true;
    }
  }

  std::vector<TrajectorySegment> segs;
  double t = 0.0;
  auto push = [&](TrajectorySegment s) {
    s.t0_s = t;
    if (s.kind == TrajectorySegment::Kind::kStraight ||
        s.kind == TrajectorySegment::Kind::kRotate) {
      s.duration_s = ProfileOf(s).Duration();
    }
    t += s.duration_s;
    segs.push_back(s);
  };
  double yaw = Heading(dir[0]);
  for (size_t i = 0; i + 1 < n; ++i) {
    TrajectorySegment st;
    st.kind = TrajectorySegment::Kind::kStraight;
    st.start = w[i] + dir[i] * td[i];
    st.yaw0 = Heading(dir[i]);
    st.length_m = std::max(0.0, len[i] - td[i] - td[i + 1]);
    st.v_in = moving(i) ? v : 0.0;
    st.v_out = moving(i + 1) && i + 1 < n - 1 ? v : 0.0;
    st.accel = a;
    st.v_peak = PeakSpeed(st.length_m, st.v_in, st.v_out, v, a);
    if (st.length_m > 1e-9) push(st);
    yaw = st.yaw0;
    const size_t k = i + 1;
    if (k + 1 >= n) break;
    if (corner[k] == Corner::kArc) {
      TrajectorySegment arc;
      arc.kind = TrajectorySegment::Kind::kArc;
      arc.start = w[k] - dir[i] * td[k];
      arc.yaw0 = yaw;
      arc.radius_m = radius[k];
      arc.angle_rad = phi[k];
      arc.v_peak = v;
      arc.duration_s = radius[k] * std::abs(phi[k]) / v;
      push(arc);
    } else if (corner[k] == Corner::kStop) {
      const double turn = phi[k] + (spin[k] ? (phi[k] >= 0 ? 2 * M_PI : -2 * M_PI) : 0.0);
      if (pause[k] && spec.pause_s > 0) {
        TrajectorySegment p;
        p.kind = TrajectorySegment::Kind::kPause;
        p.start = w[k];
        p.yaw0 = yaw;
        p.duration_s = spec.pause_s;
        push(p);
      }
      if (std::abs(turn) > 1e-9) {
        TrajectorySegment r;
        r.kind = TrajectorySegment::Kind::kRotate;
        r.start = w[k];
        r.yaw0 = yaw;
        r.angle_rad = turn;
        r.rate = spec.yaw_rate_radps;
        r.accel = 2.0 * spec.yaw_rate_radps;  // reaches the rate in 0.5 s
        push(r);
      }
    }
  }
  return Trajectory(start_time_ns, std::move(segs));
}

}  // namespace viwid::sim
