#include "viwid/daemon/translate.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Cholesky>

#include "viwid/csi/subcarriers.h"
#include "viwid/io/validate.h"

namespace viwid::daemon {

Eigen::Isometry3d ToIsometry(const v1::Pose& pose) {
  const auto& q = pose.orientation();
  Eigen::Quaterniond rot(q.w(), q.x(), q.y(), q.z());
  if (rot.norm() > 0.0) {
    rot.normalize();
  } else {
    rot = Eigen::Quaterniond::Identity();
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rot.toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position().x(), pose.position().y(),
                                    pose.position().z());
  return t;
}

void ToProto(const Eigen::Isometry3d& t, v1::Pose* pose) {
  Eigen::Quaterniond q(t.rotation());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // one canonical sign on the wire
  auto* p = pose->mutable_position();
  p->set_x(t.translation().x());
  p->set_y(t.translation().y());
  p->set_z(t.translation().z());
  auto* o = pose->mutable_orientation();
  o->set_x(q.x());
  o->set_y(q.y());
  o->set_z(q.z());
  o->set_w(q.w());
}

est::OdometrySample ToOdometrySample(const v1::Odometry& msg) {
  est::OdometrySample s;
  s.t_ns = msg.timestamp_ns();
  s.odom_T_body = ToIsometry(msg.pose());
  if (msg.increment_covariance_size() == 36) {
    est::Matrix6d c;
    for (int r = 0; r < 6; ++r) {
      for (int k = 0; k < 6; ++k) c(r, k) = msg.increment_covariance(r * 6 + k);
    }
    s.increment_covariance = c;
  }
  return s;
}

est::BearingMeasurement ToBearingMeasurement(const v1::Bearing& msg) {
  est::BearingMeasurement b;
  b.t_ns = msg.timestamp_ns();
  b.ap_id = msg.ap_mac();
  b.azimuth_rad = msg.azimuth_rad();
  b.sigma_rad = msg.sigma_rad();
  b.rssi_dbm = msg.rssi_dbm();
  b.quality = msg.quality();
  b.front_back_ambiguous = msg.front_back_ambiguous();
  return b;
}

namespace {

csi::Bandwidth ToBandwidth(v1::Bandwidth bw) {
  switch (bw) {
    case v1::BANDWIDTH_20MHZ: return csi::Bandwidth::k20MHz;
    case v1::BANDWIDTH_40MHZ: return csi::Bandwidth::k40MHz;
    case v1::BANDWIDTH_80MHZ: return csi::Bandwidth::k80MHz;
    default: return csi::Bandwidth::kUnknown;
  }
}

}  // namespace

bool ToCsiPacket(const v1::CsiPacket& msg, csi::CsiPacket* out, std::string* error) {
  out->t_ns = msg.timestamp_ns();
  out->transmitter = msg.transmitter_mac();
  out->channel = static_cast<int>(msg.channel());
  out->bandwidth = ToBandwidth(msg.bandwidth());
  out->center_frequency_hz = msg.center_frequency_hz();
  out->num_rx = static_cast<int>(msg.num_rx());
  out->num_tx = static_cast<int>(msg.num_tx());
  out->rssi_dbm = msg.rssi_dbm();
  switch (msg.subcarrier_table()) {
    case v1::SUBCARRIER_TABLE_CUSTOM:
      out->subcarriers.assign(msg.subcarrier_indices().begin(), msg.subcarrier_indices().end());
      break;
    case v1::SUBCARRIER_TABLE_VHT20_DATA:
    case v1::SUBCARRIER_TABLE_VHT40_DATA:
    case v1::SUBCARRIER_TABLE_VHT80_DATA:
      out->subcarriers = csi::DataSubcarriers(out->bandwidth);
      break;
    case v1::SUBCARRIER_TABLE_FULL_FFT:
      out->subcarriers = csi::FullFftSubcarriers(out->bandwidth);
      break;
    default:
      *error = "unknown subcarrier table";
      return false;
  }
  const size_t n = static_cast<size_t>(msg.csi_size()) / 2;
  if (out->subcarriers.empty() ||
      n != out->subcarriers.size() * static_cast<size_t>(out->num_rx) *
               static_cast<size_t>(out->num_tx)) {
    *error = "CSI size does not match subcarriers x rx x tx";
    return false;
  }
  out->h.resize(n);
  for (size_t i = 0; i < n; ++i) {
    out->h[i] = std::complex<float>(msg.csi(static_cast<int>(2 * i)),
                                    msg.csi(static_cast<int>(2 * i + 1)));
  }
  return true;
}

est::BearingMeasurement ToBearingMeasurement(const csi::Bearing& b) {
  est::BearingMeasurement m;
  m.t_ns = b.t_ns;
  m.ap_id = b.transmitter;
  m.azimuth_rad = b.azimuth_rad;
  m.rssi_dbm = b.rssi_dbm;
  m.quality = b.quality;
  m.front_back_ambiguous = b.front_back_ambiguous;
  return m;
}

v1::Bearing ToProto(const csi::Bearing& b) {
  v1::Bearing m;
  m.set_timestamp_ns(b.t_ns);
  m.set_ap_mac(b.transmitter);
  m.set_azimuth_rad(b.azimuth_rad);
  m.set_rssi_dbm(b.rssi_dbm);
  m.set_quality(b.quality);
  m.set_packet_count(static_cast<uint32_t>(std::max(0, b.packet_count)));
  m.set_front_back_ambiguous(b.front_back_ambiguous);
  return m;
}

v1::PoseEstimate ToProto(const est::PoseOutput& out, const v1::Pose& odometry_pose) {
  v1::PoseEstimate p;
  p.set_timestamp_ns(out.t_ns);
  ToProto(out.map_T_body, p.mutable_pose());
  ToProto(out.map_T_odom, p.mutable_map_to_odom());
  *p.mutable_odometry() = odometry_pose;
  if (out.covariance) {
    for (int r = 0; r < 6; ++r) {
      for (int k = 0; k < 6; ++k) p.add_covariance((*out.covariance)(r, k));
    }
  }
  uint32_t flags = v1::POSE_FLAGS_NONE;
  if (out.initialized) flags |= v1::POSE_FLAG_INITIALIZED;
  if (out.wifi_corrected) flags |= v1::POSE_FLAG_WIFI_CORRECTED;
  if (out.degraded) flags |= v1::POSE_FLAG_SOLVER_DEGRADED;
  p.set_flags(flags);
  p.set_num_aps(out.num_aps);
  return p;
}

namespace {

v1::ApState ToProto(est::ApState s) {
  switch (s) {
    case est::ApState::kBuffering: return v1::AP_STATE_BUFFERING;
    case est::ApState::kActive: return v1::AP_STATE_ACTIVE;
    case est::ApState::kDormant: return v1::AP_STATE_DORMANT;
  }
  return v1::AP_STATE_UNSPECIFIED;
}

est::ApState FromProto(v1::ApState s) {
  switch (s) {
    case v1::AP_STATE_BUFFERING: return est::ApState::kBuffering;
    case v1::AP_STATE_ACTIVE: return est::ApState::kActive;
    default: return est::ApState::kDormant;
  }
}

}  // namespace

void ToProto(const std::vector<est::ApEstimate>& aps, int64_t timestamp_ns, v1::ApMap* map) {
  map->Clear();
  map->set_timestamp_ns(timestamp_ns);
  map->set_frame_id("map");
  for (const auto& ap : aps) {
    auto* e = map->add_aps();
    e->set_ap_mac(ap.ap_id);
    e->mutable_position()->set_x(ap.position.x());
    e->mutable_position()->set_y(ap.position.y());
    e->mutable_position()->set_z(ap.position.z());
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) e->add_covariance(ap.covariance(r, k));
    }
    e->set_observation_count(ap.observations);
    e->set_first_seen_ns(ap.first_seen_ns);
    e->set_last_seen_ns(ap.last_seen_ns);
    e->set_state(ToProto(ap.state));
    e->set_bearings_gated(ap.bearings_gated);
  }
}

bool FromProto(const v1::ApMap& map, size_t max_aps, std::vector<est::ApEstimate>* aps,
               std::string* error) {
  if (static_cast<size_t>(map.aps_size()) > max_aps) {
    *error = "map holds " + std::to_string(map.aps_size()) + " APs, more than the limit of " +
             std::to_string(max_aps);
    return false;
  }
  std::vector<est::ApEstimate> out;
  std::set<std::string> seen;
  for (int i = 0; i < map.aps_size(); ++i) {
    const v1::ApEstimate& e = map.aps(i);
    const std::string where = "AP #" + std::to_string(i);
    if (!io::IsValidIdentifier(e.ap_mac(), 64)) {
      *error = where + ": malformed identifier";
      return false;
    }
    if (!seen.insert(e.ap_mac()).second) {
      *error = where + " ('" + e.ap_mac() + "'): repeated identifier";
      return false;
    }
    est::ApEstimate ap;
    ap.ap_id = e.ap_mac();
    ap.position = Eigen::Vector3d(e.position().x(), e.position().y(), e.position().z());
    if (!ap.position.allFinite() || ap.position.cwiseAbs().maxCoeff() > 1e6) {
      *error = where + " ('" + e.ap_mac() + "'): position not finite or out of range";
      return false;
    }
    if (e.covariance_size() == 9) {
      for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) ap.covariance(r, k) = e.covariance(r * 3 + k);
      }
      const bool finite = ap.covariance.allFinite();
      const bool symmetric =
          finite && (ap.covariance - ap.covariance.transpose()).cwiseAbs().maxCoeff() <=
                        1e-9 * (1.0 + ap.covariance.cwiseAbs().maxCoeff());
      if (!symmetric || Eigen::LLT<Eigen::Matrix3d>(ap.covariance).info() != Eigen::Success) {
        *error = where + " ('" + e.ap_mac() + "'): covariance not finite, symmetric and positive";
        return false;
      }
    } else if (e.covariance_size() != 0) {
      *error = where + " ('" + e.ap_mac() + "'): covariance must have 0 or 9 entries";
      return false;
    }
    ap.observations = e.observation_count();
    ap.first_seen_ns = e.first_seen_ns();
    ap.last_seen_ns = e.last_seen_ns();
    ap.state = FromProto(e.state());
    out.push_back(std::move(ap));
  }
  *aps = std::move(out);
  return true;
}

namespace {
void TurnFiguresToProto(const est::TurnConsistencyFigures& f, v1::TurnConsistencyFigures* out) {
  out->set_ap_id(f.ap_id);
  out->set_turns(static_cast<uint32_t>(f.turns));
  out->set_median_ratio(f.median_ratio);
  out->set_agreeing(f.agreeing);
  out->set_median_residual_rad(f.median_residual_rad);
  out->set_verdict(est::ToString(f.verdict));
}
}  // namespace

void ToProto(const est::TurnConsistencyReport& report, v1::TurnConsistency* out) {
  out->Clear();
  TurnFiguresToProto(report.overall, out->mutable_overall());
  for (const est::TurnConsistencyFigures& f : report.aps) TurnFiguresToProto(f, out->add_aps());
  out->set_likely_cause(est::LikelyCause(report.overall.verdict));
  out->set_ambiguous_bearings_skipped(report.ambiguous_bearings_skipped);
}

}  // namespace viwid::daemon
