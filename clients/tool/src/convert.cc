#include "viwid/tool/convert.h"

#include "viwid/csi/subcarriers.h"

namespace viwid::tool {

void ToProto(const Eigen::Isometry3d& t, v1::Pose* pose) {
  const Eigen::Quaterniond q(t.rotation());
  pose->mutable_position()->set_x(t.translation().x());
  pose->mutable_position()->set_y(t.translation().y());
  pose->mutable_position()->set_z(t.translation().z());
  pose->mutable_orientation()->set_x(q.x());
  pose->mutable_orientation()->set_y(q.y());
  pose->mutable_orientation()->set_z(q.z());
  pose->mutable_orientation()->set_w(q.w());
}

Eigen::Isometry3d FromProto(const v1::Pose& pose) {
  Eigen::Quaterniond q(pose.orientation().w(), pose.orientation().x(), pose.orientation().y(),
                       pose.orientation().z());
  if (q.norm() > 0)
    q.normalize();
  else
    q = Eigen::Quaterniond::Identity();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = q.toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position().x(), pose.position().y(), pose.position().z());
  return t;
}

v1::Envelope OdometryEnvelope(const StampedPose& pose, v1::OdometrySource source) {
  v1::Envelope e;
  v1::Odometry* o = e.mutable_odometry();
  o->set_timestamp_ns(pose.t_ns);
  ToProto(pose.pose, o->mutable_pose());
  o->set_source(source);
  return e;
}

v1::Envelope BearingEnvelope(const CsvBearing& b) {
  v1::Envelope e;
  v1::Bearing* m = e.mutable_bearing();
  m->set_timestamp_ns(b.t_ns);
  m->set_ap_mac(b.ap_id);
  m->set_azimuth_rad(b.azimuth_rad);
  m->set_rssi_dbm(b.rssi_dbm);
  m->set_front_back_ambiguous(b.front_back_ambiguous);
  return e;
}

v1::CsiPacket CsiToProto(const csi::CsiPacket& p) {
  v1::CsiPacket m;
  m.set_timestamp_ns(p.t_ns);
  m.set_transmitter_mac(p.transmitter);
  m.set_channel(static_cast<uint32_t>(p.channel));
  switch (p.bandwidth) {
    case csi::Bandwidth::k20MHz:
      m.set_bandwidth(v1::BANDWIDTH_20MHZ);
      break;
    case csi::Bandwidth::k40MHz:
      m.set_bandwidth(v1::BANDWIDTH_40MHZ);
      break;
    case csi::Bandwidth::k80MHz:
      m.set_bandwidth(v1::BANDWIDTH_80MHZ);
      break;
    default:
      m.set_bandwidth(v1::BANDWIDTH_UNSPECIFIED);
  }
  m.set_center_frequency_hz(p.center_frequency_hz);
  m.set_num_rx(static_cast<uint32_t>(p.num_rx));
  m.set_num_tx(static_cast<uint32_t>(p.num_tx));
  const bool known = p.bandwidth != csi::Bandwidth::kUnknown;
  if (known && p.subcarriers == csi::DataSubcarriers(p.bandwidth)) {
    m.set_subcarrier_table(p.bandwidth == csi::Bandwidth::k20MHz ? v1::SUBCARRIER_TABLE_VHT20_DATA
                           : p.bandwidth == csi::Bandwidth::k40MHz
                               ? v1::SUBCARRIER_TABLE_VHT40_DATA
                               : v1::SUBCARRIER_TABLE_VHT80_DATA);
  } else if (known && p.subcarriers == csi::FullFftSubcarriers(p.bandwidth)) {
    m.set_subcarrier_table(v1::SUBCARRIER_TABLE_FULL_FFT);
  } else {
    m.set_subcarrier_table(v1::SUBCARRIER_TABLE_CUSTOM);
    for (int k : p.subcarriers) m.add_subcarrier_indices(k);
  }
  m.mutable_csi()->Reserve(static_cast<int>(2 * p.h.size()));
  for (const std::complex<float>& v : p.h) {
    m.add_csi(v.real());
    m.add_csi(v.imag());
  }
  m.set_rssi_dbm(p.rssi_dbm);
  return m;
}

int64_t EnvelopeTime(const v1::Envelope& e) {
  switch (e.payload_case()) {
    case v1::Envelope::kCsi:
      return e.csi().timestamp_ns();
    case v1::Envelope::kBearing:
      return e.bearing().timestamp_ns();
    case v1::Envelope::kOdometry:
      return e.odometry().timestamp_ns();
    case v1::Envelope::kPose:
      return e.pose().timestamp_ns();
    case v1::Envelope::kMapToOdom:
      return e.map_to_odom().timestamp_ns();
    case v1::Envelope::kApMap:
      return e.ap_map().timestamp_ns();
    default:
      return 0;
  }
}

bool ParseOdometrySource(const std::string& name, v1::OdometrySource* out) {
  if (name == "vio")
    *out = v1::ODOMETRY_SOURCE_VIO;
  else if (name == "lio")
    *out = v1::ODOMETRY_SOURCE_LIO;
  else if (name == "wheel")
    *out = v1::ODOMETRY_SOURCE_WHEEL;
  else if (name == "other")
    *out = v1::ODOMETRY_SOURCE_OTHER;
  else
    return false;
  return true;
}

}  // namespace viwid::tool
