#include "viwid/tool/simulate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "viwid/io/recording.h"
#include "viwid/tool/convert.h"
#include "viwid/tool/importer.h"

namespace viwid::tool {
namespace {

sim::BearingErrorSpec Scaled(const sim::BearingErrorSpec& base, double core, double bad) {
  sim::BearingErrorSpec s = base;
  s.bias_min_rad *= core;
  s.bias_max_rad *= core;
  s.core_sigma_rad *= core;
  s.bad_noise_rad *= core;
  s.bad_offset_median_rad *= bad;
  s.bad_drift_rad_per_sqrt_s *= bad;
  return s;
}

}  // namespace

BearingCalibration CalibrateBearingErrors(sim::ScenarioConfig* config,
                                          const BearingErrorTarget& target, double tolerance,
                                          int max_iterations) {
  if (!(target.median_deg > 0) || !(target.p90_deg > target.median_deg)) {
    throw std::runtime_error("requested bearing errors need 0 < median < 90th percentile");
  }
  const sim::BearingErrorSpec base = config->bearing;
  BearingCalibration c;
  const int num_aps = config->aps.empty() ? config->num_aps : static_cast<int>(config->aps.size());
  for (c.iterations = 1; c.iterations <= max_iterations; ++c.iterations) {
    config->bearing = Scaled(base, c.core_scale, c.bad_scale);
    const sim::SimulatedRun run = sim::Simulate(*config);
    c.stats = sim::ComputeBearingStats(run.bearings, num_aps);
    if (c.stats.count < 20) throw std::runtime_error("too few bearings to calibrate against");
    const double rm = target.median_deg / c.stats.median_deg;
    const double rp = target.p90_deg / c.stats.p90_deg;
    if (std::abs(rm - 1) <= tolerance && std::abs(rp - 1) <= tolerance) return c;
    // The median sits in the good-stretch core, the 90th percentile in the
    // bad stretches: scale each by its own ratio (clamped for stability).
    c.core_scale *= std::clamp(rm, 0.5, 2.0);
    c.bad_scale *= std::clamp(rp, 0.5, 2.0);
  }
  throw std::runtime_error(
      "bearing error model did not reach median " + std::to_string(target.median_deg) +
      " deg, p90 " + std::to_string(target.p90_deg) + " deg (got " +
      std::to_string(c.stats.median_deg) + ", " + std::to_string(c.stats.p90_deg) + ")");
}

void ScaleOdometryDrift(sim::OdometrySpec* s, double f) {
  s->vio.yaw_random_walk_rad_per_sqrt_s *= f;
  s->vio.yaw_rate_bias_rad_per_s *= f;
  s->vio.scale_error *= f;
  s->vio.translation_random_walk_m_per_sqrt_m *= f;
  s->vio.z_random_walk_m_per_sqrt_m *= f;
  s->wheel.scale_error *= f;
  s->wheel.wheelbase_error *= f;
  s->wheel.yaw_error_per_m *= f;
  s->wheel.translation_noise_per_sqrt_m *= f;
  s->wheel.yaw_noise_per_sqrt_m *= f;
  s->wheel.yaw_noise_per_sqrt_rad *= f;
}

std::vector<v1::Envelope> OdometryEnvelopes(const sim::SimulatedRun& run) {
  std::vector<v1::Envelope> out;
  out.reserve(run.odometry.size());
  const v1::OdometrySource source = run.config.odometry.kind == sim::OdometryKind::kWheelLike
                                        ? v1::ODOMETRY_SOURCE_WHEEL
                                        : v1::ODOMETRY_SOURCE_VIO;
  for (const sim::OdometrySample& o : run.odometry) {
    v1::Envelope e = OdometryEnvelope({o.t_ns, o.odom_T_body}, source);
    if (o.increment_covariance) {
      const sim::Matrix6d& c = *o.increment_covariance;
      for (int r = 0; r < 6; ++r)
        for (int k = 0; k < 6; ++k) e.mutable_odometry()->add_increment_covariance(c(r, k));
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<v1::Envelope> BearingModeEnvelopes(const sim::SimulatedRun& run) {
  std::vector<v1::Envelope> out = OdometryEnvelopes(run);
  out.reserve(out.size() + run.bearings.size());
  for (const sim::SimulatedBearing& b : run.bearings) {
    v1::Envelope e = BearingEnvelope({b.t_ns, b.ap_id, b.azimuth_rad, b.rssi_dbm});
    e.mutable_bearing()->set_front_back_ambiguous(b.front_back_ambiguous);
    out.push_back(std::move(e));
  }
  return MergeByTime(std::move(out));
}

int ChannelForBandwidth(int mhz) {
  switch (mhz) {
    case 20:
      return 36;
    case 40:
      return 38;
    case 80:
      return 42;
    default:
      throw std::runtime_error("bandwidth must be 20, 40 or 80 MHz");
  }
}

RecordingCounts WriteSimulatedRecording(const sim::SimulatedRun& run,
                                        const sim::CsiStreamOptions* csi, const std::string& path,
                                        const v1::RecordingHeader& header) {
  io::RecordingWriter w;
  std::string error;
  if (!w.Open(path, header, &error)) throw std::runtime_error(error);
  auto append = [&](const v1::Envelope& e) {
    if (!w.Append(e, &error)) throw std::runtime_error(error);
  };
  RecordingCounts n;
  if (!csi) {
    for (const v1::Envelope& e : BearingModeEnvelopes(run)) {
      append(e);
      e.has_odometry() ? ++n.odometry : ++n.bearings;
    }
  } else {
    // Two sorted streams merged on the fly: odometry (in memory, small) and
    // CSI (generated packet by packet). Odometry first at equal times.
    const std::vector<v1::Envelope> odo = OdometryEnvelopes(run);
    size_t next = 0;
    sim::CsiStream stream(run, *csi);
    csi::CsiPacket packet;
    sim::CsiPacketInfo info;
    v1::Envelope e;
    while (stream.Next(&packet, &info)) {
      while (next < odo.size() && odo[next].odometry().timestamp_ns() <= packet.t_ns) {
        append(odo[next++]);
      }
      *e.mutable_csi() = CsiToProto(packet);
      append(e);
      ++n.csi;
    }
    while (next < odo.size()) append(odo[next++]);
    n.odometry = odo.size();
    n.csi_below_sensitivity = stream.below_sensitivity();
  }
  if (!w.Close(&error)) throw std::runtime_error(error);
  n.bytes = w.bytes_written();
  return n;
}

}  // namespace viwid::tool
