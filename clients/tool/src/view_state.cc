#include "viwid/tool/view_state.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "viwid/tool/convert.h"
#include "viwid/tool/eval.h"

namespace viwid::tool {

namespace {

double YawOfQuaternion(const v1::Quaternion& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                    1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

constexpr double kViewTwoPi = 6.283185307179586;

double WrapAngle(double a) { return std::remainder(a, kViewTwoPi); }

// Fixed decimals keep the JSON short (mm and mrad are below what is drawn);
// JSON has no NaN or infinity: null.
void AppendNum(std::string* out, double v, int decimals = 3) {
  if (!std::isfinite(v)) {
    *out += "null";
    return;
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  *out += buf;
}

void AppendInt(std::string* out, uint64_t v) { *out += std::to_string(v); }

// AP ids come from the network: escaped, control characters included.
void AppendStr(std::string* out, const std::string& s) {
  *out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      *out += '\\';
      *out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      *out += buf;
    } else {
      *out += ch;
    }
  }
  *out += '"';
}

template <typename T>
void ThinOlderHalf(std::deque<T>* items, size_t cap) {
  if (items->size() <= cap) return;
  // Every other item of the older half goes: resolution degrades with age,
  // the recent half stays whole, the size drops to ~3/4 of the cap.
  const size_t half = items->size() / 2;
  std::deque<T> kept;
  for (size_t i = 0; i < items->size(); ++i) {
    if (i >= half || i % 2 == 0) kept.push_back(std::move((*items)[i]));
  }
  items->swap(kept);
}

}  // namespace

bool ViewTrack::Add(int64_t t_ns, double x, double y, double yaw) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw)) return false;
  if (!points_.empty()) {
    const ViewPoint& last = points_.back();
    const double step = std::hypot(x - last.x, y - last.y);
    const double turn = std::fabs(WrapAngle(yaw - last.yaw));
    const double dt = static_cast<double>(t_ns - last.t_ns) * 1e-9;
    if (step < limits_.min_step_m && turn < limits_.min_turn_rad && dt < limits_.max_interval_s) {
      return false;
    }
  }
  points_.push_back({next_seq_++, t_ns, x, y, yaw});
  ThinOlderHalf(&points_, limits_.max_track_points);
  return true;
}

ViewState::ViewState(Mode mode, ViewMount mount, ViewLimits limits)
    : mode_(mode),
      mount_(mount),
      limits_(limits),
      corrected_(limits),
      odometry_(limits),
      groundtruth_(limits) {}

void ViewState::SetGroundTruth(const Trajectory& groundtruth) {
  groundtruth_full_ = groundtruth;
  if (!groundtruth.empty()) SetT0(groundtruth.front().t_ns);
  for (const StampedPose& p : groundtruth) {
    const Eigen::Vector3d t = p.pose.translation();
    const Eigen::Matrix3d r = p.pose.linear();
    groundtruth_.Add(p.t_ns, t.x(), t.y(), std::atan2(r(1, 0), r(0, 0)));
  }
}

void ViewState::OnPose(const v1::PoseEstimate& pose) {
  ++poses_received_;
  SetT0(pose.timestamp_ns());
  const v1::Pose& p = pose.pose();
  const bool kept = corrected_.Add(pose.timestamp_ns(), p.position().x(), p.position().y(),
                                   YawOfQuaternion(p.orientation()));
  const v1::Pose& o = pose.odometry();
  odometry_.Add(pose.timestamp_ns(), o.position().x(), o.position().y(),
                YawOfQuaternion(o.orientation()));
  if (kept && !groundtruth_full_.empty()) {
    Eigen::Isometry3d gt;
    if (InterpolatePose(groundtruth_full_, pose.timestamp_ns(), 1.0, &gt)) {
      const double e = std::hypot(p.position().x() - gt.translation().x(),
                                  p.position().y() - gt.translation().y());
      error_.push_back({next_error_seq_++, pose.timestamp_ns(), e});
      ThinOlderHalf(&error_, limits_.max_track_points);
    }
  }
  pose_ = pose;
}

void ViewState::OnApMap(const v1::ApMap& map) {
  ++maps_received_;
  if (mode_ == Mode::kLive) maps_.clear();
  maps_.push_back({next_map_seq_++, map});
  ThinOlderHalf(&maps_, limits_.max_maps);
}

void ViewState::OnMapToOdom(const v1::MapToOdom& m) { map_to_odom_ = m.transform(); }

void ViewState::OnStatus(const v1::Status& status) {
  status_ = status;
  status_changed_ = true;
}

void ViewState::OnBearing(const v1::Bearing& bearing) {
  ++bearings_received_;
  if (!pose_) return;  // no robot to draw it from yet
  const v1::Pose& p = pose_->pose();
  const double yaw = YawOfQuaternion(p.orientation());
  const double c = std::cos(yaw), s = std::sin(yaw);
  ViewRay r;
  r.seq = next_ray_seq_++;
  r.t_ns = bearing.timestamp_ns();
  r.ap = bearing.ap_mac();
  r.x = p.position().x() + c * mount_.x - s * mount_.y;
  r.y = p.position().y() + s * mount_.x + c * mount_.y;
  r.angle = WrapAngle(yaw + mount_.yaw + bearing.azimuth_rad());
  r.ambiguous = bearing.front_back_ambiguous();
  if (!std::isfinite(r.angle)) return;
  rays_.push_back(std::move(r));
  if (mode_ == Mode::kLive) {
    while (rays_.size() > limits_.live_bearings) rays_.pop_front();
  } else {
    ThinOlderHalf(&rays_, limits_.max_bearings);
  }
}

namespace {

// Times go out as seconds since the first timestamp (t0), so 3 decimals
// hold milliseconds however large sensor time is.
struct ViewJson {
  int64_t t0_ns;
  std::string out;

  void T(int64_t t_ns) { AppendNum(&out, static_cast<double>(t_ns - t0_ns) * 1e-9); }

  // "key":[item,...], of the items after `after_seq`. Every stored sequence
  // is in increasing seq order (thinning keeps the order), so the sent part
  // is skipped by bisection, not scanned.
  template <typename Item, typename WriteItem>
  void Sequence(const char* key, const std::deque<Item>& items, uint64_t after_seq,
                WriteItem write_item) {
    out += '"';
    out += key;
    out += "\":[";
    const auto from = std::partition_point(
        items.begin(), items.end(), [after_seq](const Item& i) { return i.seq <= after_seq; });
    for (auto it = from; it != items.end(); ++it) {
      if (it != from) out += ',';
      write_item(*it);
    }
    out += "],";
  }

  // [seq, t, x, y, yaw]
  void Points(const char* key, const std::deque<ViewPoint>& pts, uint64_t after_seq) {
    Sequence(key, pts, after_seq, [this](const ViewPoint& p) {
      out += '[';
      AppendInt(&out, p.seq);
      out += ',';
      T(p.t_ns);
      for (const double v : {p.x, p.y, p.yaw}) {
        out += ',';
        AppendNum(&out, v);
      }
      out += ']';
    });
  }

  void Map(const ViewMap& m) {
    out += "{\"seq\":";
    AppendInt(&out, m.seq);
    out += ",\"t\":";
    T(m.map.timestamp_ns());
    out += ",\"aps\":[";
    bool first = true;
    for (const v1::ApEstimate& ap : m.map.aps()) {
      if (!first) out += ',';
      first = false;
      out += "{\"id\":";
      AppendStr(&out, ap.ap_mac());
      out += ",\"x\":";
      AppendNum(&out, ap.position().x());
      out += ",\"y\":";
      AppendNum(&out, ap.position().y());
      // The x-y block of the 3x3 covariance, for the 2-sigma ellipse.
      out += ",\"cov\":";
      if (ap.covariance_size() == 9) {
        out += '[';
        AppendNum(&out, ap.covariance(0), 6);
        out += ',';
        AppendNum(&out, ap.covariance(1), 6);
        out += ',';
        AppendNum(&out, ap.covariance(4), 6);
        out += ']';
      } else {
        out += "null";
      }
      out += ",\"state\":";
      AppendStr(&out, ap.state() == v1::AP_STATE_BUFFERING ? "buffering"
                      : ap.state() == v1::AP_STATE_ACTIVE  ? "active"
                      : ap.state() == v1::AP_STATE_DORMANT ? "dormant"
                                                           : "unknown");
      out += ",\"accepted\":";
      AppendInt(&out, ap.observation_count());
      out += ",\"gated\":";
      AppendInt(&out, ap.bearings_gated());
      out += ",\"last\":";
      T(ap.last_seen_ns());
      out += '}';
    }
    out += "]}";
  }

  void Maps(const std::deque<ViewMap>& maps, uint64_t after_seq) {
    Sequence("maps", maps, after_seq, [this](const ViewMap& m) { Map(m); });
  }

  // [seq, t, ap, x, y, angle, ambiguous]
  void Rays(const std::deque<ViewRay>& rays, uint64_t after_seq) {
    Sequence("rays", rays, after_seq, [this](const ViewRay& r) {
      out += '[';
      AppendInt(&out, r.seq);
      out += ',';
      T(r.t_ns);
      out += ',';
      AppendStr(&out, r.ap);
      for (const double v : {r.x, r.y, r.angle}) {
        out += ',';
        AppendNum(&out, v);
      }
      out += r.ambiguous ? ",1]" : ",0]";
    });
  }

  // [seq, t, error]
  template <typename E>
  void Errors(const std::deque<E>& errors, uint64_t after_seq) {
    Sequence("error", errors, after_seq, [this](const E& e) {
      out += '[';
      AppendInt(&out, e.seq);
      out += ',';
      T(e.t_ns);
      out += ',';
      AppendNum(&out, e.error_m);
      out += ']';
    });
  }

  void Pose(const std::optional<v1::PoseEstimate>& pose) {
    out += "\"pose\":";
    if (!pose) {
      out += "null,";
      return;
    }
    out += "{\"t\":";
    T(pose->timestamp_ns());
    out += ',';
    XyYaw(pose->pose());
    out += ",\"flags\":";
    AppendInt(&out, pose->flags());
    out += ",\"num_aps\":";
    AppendInt(&out, pose->num_aps());
    out += ",\"latency_ms\":";
    AppendNum(&out, static_cast<double>(pose->latency_ns()) * 1e-6);
    out += "},";
  }

  // The latest map <- odom correction: how far viwid moved the odometry.
  void Correction(const std::optional<v1::Pose>& m) {
    out += "\"map_to_odom\":";
    if (!m) {
      out += "null,";
      return;
    }
    out += '{';
    XyYaw(*m);
    out += "},";
  }

  // "x":…,"y":…,"yaw":… of a pose: what the page draws of it.
  void XyYaw(const v1::Pose& p) {
    out += "\"x\":";
    AppendNum(&out, p.position().x());
    out += ",\"y\":";
    AppendNum(&out, p.position().y());
    out += ",\"yaw\":";
    AppendNum(&out, YawOfQuaternion(p.orientation()));
  }

  // The closing counters of every event (the page shows them as they are).
  void Counts(uint64_t poses, uint64_t bearings, uint64_t maps) {
    out += "\"poses_received\":";
    AppendInt(&out, poses);
    out += ",\"bearings_received\":";
    AppendInt(&out, bearings);
    out += ",\"maps_received\":";
    AppendInt(&out, maps);
    out += '}';
  }

  void Status(const std::optional<v1::Status>& status) {
    out += "\"status\":";
    std::string json;
    google::protobuf::util::JsonPrintOptions jo;
    jo.preserve_proto_field_names = true;
    if (!status || !google::protobuf::util::MessageToJsonString(*status, &json, jo).ok()) {
      json = "null";
    }
    out += json;
    out += ',';
  }
};

}  // namespace

std::string ViewState::SnapshotJson() const {
  ViewJson j{t0_ns_.value_or(0), "{"};
  j.out += "\"mode\":";
  AppendStr(&j.out, mode_ == Mode::kLive ? "live" : "recording");
  j.out += ",\"source\":";
  AppendStr(&j.out, source_);
  j.out += ",\"t0_ns\":";
  AppendStr(&j.out, std::to_string(j.t0_ns));
  j.out += ',';
  j.Points("corrected", corrected_.points(), 0);
  j.Points("odometry", odometry_.points(), 0);
  j.Points("groundtruth", groundtruth_.points(), 0);
  j.Errors(error_, 0);
  j.Maps(maps_, 0);
  j.Rays(rays_, 0);
  j.Pose(pose_);
  j.Correction(map_to_odom_);
  j.Status(status_);
  j.Counts(poses_received_, bearings_received_, maps_received_);
  return j.out;
}

std::string ViewState::UpdateJson() {
  const uint64_t map_seq = next_map_seq_ - 1, ray_seq = next_ray_seq_ - 1;
  const uint64_t error_seq = next_error_seq_ - 1;
  if (poses_received_ == sent_poses_ && map_seq == sent_map_ && ray_seq == sent_ray_ &&
      !status_changed_) {
    return "";
  }
  ViewJson j{t0_ns_.value_or(0), "{"};
  j.Points("corrected", corrected_.points(), sent_corrected_);
  j.Points("odometry", odometry_.points(), sent_odometry_);
  j.Errors(error_, sent_error_);
  j.Maps(maps_, sent_map_);
  j.Rays(rays_, sent_ray_);
  j.Pose(pose_);
  j.Correction(map_to_odom_);
  if (status_changed_) j.Status(status_);
  j.Counts(poses_received_, bearings_received_, maps_received_);
  sent_corrected_ = corrected_.last_seq();
  sent_odometry_ = odometry_.last_seq();
  sent_error_ = error_seq;
  sent_map_ = map_seq;
  sent_ray_ = ray_seq;
  sent_poses_ = poses_received_;
  status_changed_ = false;
  return j.out;
}

}  // namespace viwid::tool
