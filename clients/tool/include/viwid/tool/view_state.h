// What `viwid view` keeps of a daemon's output (or of a recording) and the
// JSON it sends to the page. Everything is bounded, whatever the run's length
// and the pose rate:
// - trajectories are decimated as they come (a point is kept when the robot
//   moved 5 cm, turned 0.1 rad or 1 s passed) and, when full, the older half
//   is thinned to every other point: hours of trajectory stay within the cap
//   with the recent part at full resolution;
// - AP maps: the latest one live; a recording keeps a thinned history for the
//   time slider;
// - bearings: a ring of the latest (live) or a thinned history (recording).
// Not thread-safe: the caller serializes access.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "viwid/tool/tum.h"
#include "viwid/v1/estimates.pb.h"
#include "viwid/v1/sensors.pb.h"
#include "viwid/v1/status.pb.h"

namespace viwid::tool {

struct ViewLimits {
  size_t max_track_points = 20000;  // per trajectory
  size_t max_maps = 2000;           // AP maps kept for the slider (recording)
  size_t max_bearings = 50000;      // bearings kept for the slider (recording)
  size_t live_bearings = 256;       // bearings kept live (the latest rays)
  double min_step_m = 0.05;
  double min_turn_rad = 0.1;
  double max_interval_s = 1.0;
};

struct ViewPoint {
  uint64_t seq = 0;  // increasing per track: the page skips points it already has
  int64_t t_ns = 0;
  double x = 0, y = 0, yaw = 0;
};

// A decimated, bounded trajectory.
class ViewTrack {
 public:
  explicit ViewTrack(const ViewLimits& limits) : limits_(limits) {}
  // True when the point was kept.
  bool Add(int64_t t_ns, double x, double y, double yaw);
  const std::deque<ViewPoint>& points() const { return points_; }
  uint64_t last_seq() const { return next_seq_ - 1; }

 private:
  ViewLimits limits_;
  std::deque<ViewPoint> points_;
  uint64_t next_seq_ = 1;
};

// One bearing as a ray in the map frame: from the array's position at the
// latest pose, at azimuth + array mount yaw + robot yaw.
struct ViewRay {
  uint64_t seq = 0;
  int64_t t_ns = 0;
  std::string ap;
  double x = 0, y = 0, angle = 0;
  bool ambiguous = false;  // linear array: the mirror image is as likely
};

struct ViewMap {
  uint64_t seq = 0;
  v1::ApMap map;
};

// The array's mounting on the robot (DaemonConfig.array), to draw bearings.
struct ViewMount {
  double x = 0, y = 0, yaw = 0;
};

class ViewState {
 public:
  enum class Mode { kLive, kRecording };
  ViewState(Mode mode, ViewMount mount, ViewLimits limits = {});

  void OnPose(const v1::PoseEstimate& pose);
  void OnApMap(const v1::ApMap& map);
  void OnMapToOdom(const v1::MapToOdom& m);
  void OnStatus(const v1::Status& status);
  void OnBearing(const v1::Bearing& bearing);
  // Ground truth for the XY error (unaligned: the frames coincide at the
  // start, as the estimator's do). Call before the poses.
  void SetGroundTruth(const Trajectory& groundtruth);
  void SetSource(const std::string& source) { source_ = source; }

  // The whole state: the first event of every stream.
  std::string SnapshotJson() const;
  // What changed since the previous call (new points, the newest pose, map,
  // status, rays); empty when nothing did.
  std::string UpdateJson();

  uint64_t poses_received() const { return poses_received_; }
  const ViewTrack& corrected() const { return corrected_; }
  const ViewTrack& odometry() const { return odometry_; }
  size_t maps_kept() const { return maps_.size(); }
  size_t rays_kept() const { return rays_.size(); }
  size_t error_points() const { return error_.size(); }

 private:
  struct ErrorPoint {
    uint64_t seq = 0;
    int64_t t_ns = 0;
    double error_m = 0;
  };
  Mode mode_;
  ViewMount mount_;
  ViewLimits limits_;
  std::string source_;
  ViewTrack corrected_, odometry_, groundtruth_;
  Trajectory groundtruth_full_;
  std::deque<ErrorPoint> error_;
  uint64_t next_error_seq_ = 1;
  std::deque<ViewMap> maps_;
  uint64_t next_map_seq_ = 1;
  std::deque<ViewRay> rays_;
  uint64_t next_ray_seq_ = 1;
  std::optional<v1::PoseEstimate> pose_;
  std::optional<v1::Status> status_;
  std::optional<v1::Pose> map_to_odom_;
  // Times go to the page relative to the first pose (or ground truth), fixed
  // from then on. A daemon publishes an empty map at time 0 before any input,
  // so maps do not set it.
  std::optional<int64_t> t0_ns_;
  void SetT0(int64_t t_ns) {
    if (!t0_ns_) t0_ns_ = t_ns;
  }
  uint64_t poses_received_ = 0, maps_received_ = 0, bearings_received_ = 0;
  // What UpdateJson sent last.
  uint64_t sent_corrected_ = 0, sent_odometry_ = 0, sent_error_ = 0, sent_map_ = 0, sent_ray_ = 0;
  uint64_t sent_poses_ = 0;
  bool status_changed_ = false;
};

}  // namespace viwid::tool
