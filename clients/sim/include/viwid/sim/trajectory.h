// A drivable planar robot trajectory: straight runs with speed ramps, arcs at
// moderate corners, in-place rotations at sharp ones, pauses. Evaluated
// analytically at any time (truth for bearings and CSI packets between
// odometry samples).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace viwid::sim {

struct TrajectorySegment {
  enum class Kind { kStraight, kArc, kRotate, kPause };
  Kind kind = Kind::kPause;
  double t0_s = 0.0;  // start, seconds since the trajectory's start
  double duration_s = 0.0;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  double yaw0 = 0.0;
  // kStraight: trapezoidal speed from v_in to v_peak to v_out over `length`.
  double length_m = 0.0;
  double v_in = 0.0, v_peak = 0.0, v_out = 0.0, accel = 0.0;
  // kArc: constant speed v_peak along a circle of `radius`, turning `angle` (signed).
  // kRotate: turning `angle` (signed) in place, trapezoidal rate (rate, accel).
  double radius_m = 0.0;
  double angle_rad = 0.0;
  double rate = 0.0;
};

class Trajectory {
 public:
  Trajectory() = default;
  Trajectory(int64_t start_time_ns, std::vector<TrajectorySegment> segments);

  // world_T_body at t_ns (clamped to [start, end]); body on the floor (z = 0).
  Eigen::Isometry3d PoseAt(int64_t t_ns) const;
  // Planar state (x, y, yaw) at t_ns.
  Eigen::Vector3d StateAt(int64_t t_ns) const;

  int64_t start_time_ns() const { return start_time_ns_; }
  double duration_s() const;
  double length_m() const;
  const std::vector<TrajectorySegment>& segments() const { return segments_; }

 private:
  int64_t start_time_ns_ = 0;
  std::vector<TrajectorySegment> segments_;
};

struct PathSpec;
struct FloorPlan;

// Builds a trajectory through `waypoints` (start at the first, heading to the
// second). Consecutive duplicates are ignored. Throws std::invalid_argument on
// fewer than two distinct waypoints or bad speeds.
Trajectory BuildTrajectory(const std::vector<Eigen::Vector2d>& waypoints, const PathSpec& spec,
                           int64_t start_time_ns, uint64_t seed);

// Generates a path on the floor plan lasting at least duration_s (office
// loops with revisits and room visits, or laps of the outer corridor).
Trajectory GeneratePath(const FloorPlan& floor, const PathSpec& spec, double duration_s,
                        int64_t start_time_ns, uint64_t seed);

}  // namespace viwid::sim
