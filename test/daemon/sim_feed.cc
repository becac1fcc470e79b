#include "sim_feed.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "viwid/csi/array_geometry.h"
#include "viwid/csi/subcarriers.h"
#include "viwid/daemon/translate.h"
#include "viwid/sim/channel_sim.h"

namespace viwid::daemon::testing {

namespace {

void AddCsi(const FeedOptions& o, const sim::SimulatedRun& run, std::vector<v1::Envelope>* out) {
  CsiSynthesizer synth(run, 20, o.csi_snr_db, o.seed);
  std::mt19937_64 rng(o.seed * 104729 + 3);
  std::uniform_real_distribution<double> jitter(0.7, 1.3);
  const int64_t t0 = run.truth.front().t_ns;
  const int64_t t1 = run.truth.back().t_ns;
  const double period_ns = 1e9 / o.csi_packets_per_s;
  for (size_t a = 0; a < run.aps.size(); ++a) {
    for (double t = static_cast<double>(t0) + period_ns * jitter(rng) * a / run.aps.size();
         t < static_cast<double>(t1); t += period_ns * jitter(rng)) {
      out->push_back(synth.Packet(a, static_cast<int64_t>(t)));
    }
  }
}

int64_t TimeOf(const v1::Envelope& e) {
  if (e.has_odometry()) return e.odometry().timestamp_ns();
  if (e.has_bearing()) return e.bearing().timestamp_ns();
  return e.csi().timestamp_ns();
}

}  // namespace

v1::Envelope BearingEnvelope(const sim::SimulatedBearing& b) {
  v1::Envelope e;
  auto* m = e.mutable_bearing();
  m->set_timestamp_ns(b.t_ns);
  m->set_ap_mac(b.ap_id);
  m->set_azimuth_rad(b.azimuth_rad);
  m->set_rssi_dbm(b.rssi_dbm);
  m->set_front_back_ambiguous(b.front_back_ambiguous);
  return e;
}

v1::Envelope OdometryEnvelope(const sim::OdometrySample& s) {
  v1::Envelope e;
  auto* o = e.mutable_odometry();
  o->set_timestamp_ns(s.t_ns);
  ToProto(s.odom_T_body, o->mutable_pose());
  if (s.increment_covariance) {
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 6; ++c) {
        // Symmetrize exactly: the validators check symmetry.
        o->add_increment_covariance(
            0.5 * ((*s.increment_covariance)(r, c) + (*s.increment_covariance)(c, r)));
      }
    }
  }
  o->set_source(v1::ODOMETRY_SOURCE_WHEEL);
  return e;
}

struct CsiSynthesizer::Impl {
  csi::ArrayGeometry array = csi::ArrayGeometry::Square19mm();
  const sim::SimulatedRun* run = nullptr;
  std::vector<sim::ChannelSimulator> channels;  // one per AP
  sim::Scene scene;
  double snr_db = 25.0;
  v1::Bandwidth bandwidth = v1::BANDWIDTH_20MHZ;
  v1::SubcarrierTable table = v1::SUBCARRIER_TABLE_VHT20_DATA;
  std::mt19937_64 rng;
};

CsiSynthesizer::CsiSynthesizer(const sim::SimulatedRun& run, int bandwidth_mhz, double snr_db,
                               uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  impl_->run = &run;
  impl_->snr_db = snr_db;
  impl_->rng.seed(seed * 7919 + 17);
  impl_->scene.reflectors = sim::BoxRoom(0, 0, run.floor.width_m, run.floor.depth_m, 0, 3.0);
  impl_->scene.tx_power_dbm = 20.0;
  sim::RadioConfig radio;
  if (bandwidth_mhz == 80) {
    radio.channel = 42;
    radio.bandwidth = csi::Bandwidth::k80MHz;
    impl_->bandwidth = v1::BANDWIDTH_80MHZ;
    impl_->table = v1::SUBCARRIER_TABLE_VHT80_DATA;
  } else {
    radio.channel = 36;
    radio.bandwidth = csi::Bandwidth::k20MHz;
  }
  for (const auto& ap : run.aps) {
    radio.transmitter = ap.id;
    impl_->channels.emplace_back(radio, sim::Impairments{});
  }
}

CsiSynthesizer::~CsiSynthesizer() = default;

v1::Envelope CsiSynthesizer::Packet(size_t ap, int64_t t_ns) {
  const sim::SimulatedRun& run = *impl_->run;
  const sim::ChannelSimulator& channel = impl_->channels[ap];
  const Eigen::Isometry3d world_T_array = run.trajectory.PoseAt(t_ns) * run.body_T_array;
  const sim::PathSet paths = sim::GeometricPaths(impl_->array, world_T_array, run.aps[ap].position,
                                                 impl_->scene, channel.center_frequency_hz());
  const csi::CsiPacket p = channel.Packet(impl_->array, paths, impl_->snr_db, t_ns, impl_->rng);
  v1::Envelope e;
  auto* c = e.mutable_csi();
  c->set_timestamp_ns(p.t_ns);
  c->set_transmitter_mac(p.transmitter);
  c->set_channel(static_cast<uint32_t>(p.channel));
  c->set_bandwidth(impl_->bandwidth);
  c->set_num_rx(static_cast<uint32_t>(p.num_rx));
  c->set_num_tx(static_cast<uint32_t>(p.num_tx));
  c->set_subcarrier_table(impl_->table);
  c->mutable_csi()->Reserve(static_cast<int>(2 * p.h.size()));
  for (const auto& v : p.h) {
    c->add_csi(v.real());
    c->add_csi(v.imag());
  }
  c->set_rssi_dbm(std::clamp(p.rssi_dbm, -100.0, 0.0));
  return e;
}

Feed MakeFeed(const FeedOptions& o) {
  sim::ScenarioConfig config = sim::OfficeScenario(o.odometry, o.duration_s, o.seed);
  config.odometry.rate_hz = o.odometry_rate_hz;
  auto& w = config.odometry.wheel;
  w.scale_error *= o.odometry_drift_scale;
  w.wheelbase_error *= o.odometry_drift_scale;
  w.yaw_error_per_m *= o.odometry_drift_scale;
  auto& b = config.bearing;
  for (double* v :
       {&b.bias_min_rad, &b.bias_max_rad, &b.core_sigma_rad, &b.bad_offset_median_rad,
        &b.bad_wild_min_rad, &b.bad_wild_max_rad, &b.bad_drift_rad_per_sqrt_s, &b.bad_noise_rad}) {
    *v *= o.bearing_error_scale;
  }
  Feed f;
  f.run = sim::Simulate(config);
  for (size_t i = 0; i < f.run.odometry.size(); ++i) {
    f.envelopes.push_back(OdometryEnvelope(f.run.odometry[i]));
    f.truth[f.run.truth[i].t_ns] = f.run.truth[i].world_T_body;
    f.odometry[f.run.odometry[i].t_ns] = f.run.odometry[i].odom_T_body;
  }
  f.num_odometry = f.run.odometry.size();
  if (o.csi) {
    AddCsi(o, f.run, &f.envelopes);
  } else {
    for (const auto& b : f.run.bearings) f.envelopes.push_back(BearingEnvelope(b));
  }
  std::stable_sort(
      f.envelopes.begin(), f.envelopes.end(),
      [](const v1::Envelope& a, const v1::Envelope& b) { return TimeOf(a) < TimeOf(b); });
  return f;
}

std::string MatchingConfigText(const sim::SimulatedRun& run) {
  const Eigen::Isometry3d& m = run.body_T_array;
  const Eigen::Vector3d ypr = m.rotation().eulerAngles(2, 1, 0);
  std::ostringstream os;
  os.precision(17);
  os << "array {\n  layout: SQUARE_19MM\n  mount_x_m: " << m.translation().x()
     << "\n  mount_y_m: " << m.translation().y() << "\n  mount_z_m: " << m.translation().z()
     << "\n  mount_yaw_rad: " << ypr[0] << "\n  mount_pitch_rad: " << ypr[1]
     << "\n  mount_roll_rad: " << ypr[2] << "\n}\n";
  return os.str();
}

XyErrors CompareXy(const std::map<int64_t, Eigen::Isometry3d>& estimate,
                   const std::map<int64_t, Eigen::Isometry3d>& truth) {
  std::vector<double> e;
  for (const auto& [t, pose] : estimate) {
    auto it = truth.find(t);
    if (it == truth.end()) continue;
    e.push_back((pose.translation() - it->second.translation()).head<2>().norm());
  }
  XyErrors r;
  r.count = e.size();
  if (e.empty()) return r;
  std::sort(e.begin(), e.end());
  r.median = e[e.size() / 2];
  r.p90 = e[std::min(e.size() - 1, static_cast<size_t>(0.9 * e.size()))];
  return r;
}

}  // namespace viwid::daemon::testing
