#include "viwid/daemon/pipeline_options.h"

#include <algorithm>
#include <cmath>

namespace viwid::daemon {

namespace {

int64_t SecondsToNs(double s) {
  if (!std::isfinite(s) || s <= 0) return 0;
  return static_cast<int64_t>(std::min(s, 1e9) * 1e9);  // clamp: no int64 overflow
}

est::EstimatorOptions ToEstimatorOptions(const v1::EstimatorConfig& c) {
  est::EstimatorOptions o;
  o.window_s = c.window_s();
  o.max_keyframes = c.max_keyframes();
  o.keyframe_interval_s = c.keyframe_interval_s();
  o.keyframe_translation_m = c.keyframe_translation_m();
  o.keyframe_rotation_rad = c.keyframe_rotation_rad();
  o.odom_sigma_trans_per_m = c.odom_sigma_trans_per_m();
  o.odom_sigma_rot_per_rad = c.odom_sigma_rot_per_rad();
  o.odom_sigma_rot_per_m = c.odom_sigma_rot_per_m();
  o.odom_sigma_trans_floor_m = c.odom_sigma_trans_floor_m();
  o.odom_sigma_rot_floor_rad = c.odom_sigma_rot_floor_rad();
  o.bearing_sigma_rad = c.bearing_sigma_rad();
  o.min_rssi_dbm = c.min_bearing_rssi_dbm();
  switch (c.loss()) {
    case v1::EstimatorConfig::CAUCHY: o.loss = est::RobustLoss::kCauchy; break;
    case v1::EstimatorConfig::TRIVIAL: o.loss = est::RobustLoss::kTrivial; break;
    default: o.loss = est::RobustLoss::kHuber; break;
  }
  o.loss_scale = c.loss_scale();
  o.gate_rad = c.gate_rad();
  o.thin_bearings_per_keyframe = c.thin_bearings_per_keyframe();
  o.ap_init = c.ap_init() == v1::EstimatorConfig::RSSI_PEAK ? est::ApInitMethod::kRssiPeak
                                                            : est::ApInitMethod::kTriangulation;
  o.ap_height_m = c.ap_height_m();
  o.ap_height_sigma_m = c.ap_height_sigma_m();
  o.ap_dormant_after_s = c.ap_dormant_after_s();
  o.max_aps = c.max_aps();
  o.ap_bias_sigma_rad = c.ap_bias_sigma_rad();
  o.max_iterations = c.max_iterations();
  o.max_solve_time_s = c.max_solve_time_s();
  o.num_threads = std::max<uint32_t>(1, c.num_threads());
  o.pose_covariance = c.pose_covariance();
  switch (c.vertical()) {
    case v1::EstimatorConfig::FOLLOW_ODOMETRY: o.vertical = est::VerticalModel::kFollowOdometry; break;
    case v1::EstimatorConfig::GRAVITY_ONLY: o.vertical = est::VerticalModel::kGravityOnly; break;
    case v1::EstimatorConfig::FREE: o.vertical = est::VerticalModel::kFree; break;
    default: o.vertical = est::VerticalModel::kGround; break;
  }
  return o;
}

csi::FrontendOptions ToFrontendOptions(const v1::FrontendConfig& c) {
  csi::FrontendOptions o;
  switch (c.algorithm()) {
    case v1::FrontendConfig::FFT2D: o.algorithm = csi::Algorithm::kFft2d; break;
    case v1::FrontendConfig::MUSIC: o.algorithm = csi::Algorithm::kMusic; break;
    default: o.algorithm = csi::Algorithm::kPcab; break;
  }
  o.window_s = c.window_s();
  o.max_window_packets = static_cast<int>(std::min<uint32_t>(c.max_window_packets(), 1 << 20));
  o.min_window_packets = static_cast<int>(std::min<uint32_t>(c.min_window_packets(), 1 << 20));
  o.emit_rate_hz = c.emit_rate_hz();
  o.min_rssi_dbm = c.min_rssi_dbm();
  o.timestamp = c.timestamp() == v1::FrontendConfig::LAST_PACKET
                    ? csi::TimestampRule::kLastPacket
                    : csi::TimestampRule::kWindowCenter;
  o.nexmon_subband_fix = c.nexmon_subband_fix();
  o.max_transmitters = static_cast<int>(std::min<uint32_t>(c.max_aps(), 1 << 16));
  o.estimator.grid_step_rad = c.grid_step_rad();
  o.estimator.fft2d_peak = c.fft2d_peak() == v1::FrontendConfig::EARLIEST_STRONG
                               ? csi::Fft2dPeak::kEarliestStrong
                               : csi::Fft2dPeak::kStrongest;
  return o;
}

}  // namespace

Eigen::Isometry3d MountingTransform(const v1::ArrayConfig& a) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(a.mount_yaw_rad(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(a.mount_pitch_rad(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(a.mount_roll_rad(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(a.mount_x_m(), a.mount_y_m(), a.mount_z_m());
  return t;
}

std::optional<csi::ArrayGeometry> BuildArrayGeometry(const ArraySpec& spec, int channel,
                                                     std::string* error) {
  std::optional<csi::ArrayGeometry> g;
  switch (spec.layout) {
    case ArraySpec::Layout::kSquare19mm:
      g = csi::ArrayGeometry::Square19mm();
      break;
    case ArraySpec::Layout::kLinear:
      if (spec.num_antennas < 2 || spec.num_antennas > 16) {
        *error = "array.num_antennas must be 2..16 for a linear array";
        return std::nullopt;
      }
      if (spec.linear_spacing_m > 0) {
        g = csi::ArrayGeometry::UniformLinear(spec.num_antennas, spec.linear_spacing_m);
      } else {
        g = csi::ArrayGeometry::UniformLinearHalfWavelength(spec.num_antennas, channel);
        if (!g) {
          *error = "array: half-wavelength linear array needs a known channel, got " +
                   std::to_string(channel);
          return std::nullopt;
        }
      }
      break;
    case ArraySpec::Layout::kCustom: {
      std::string why;
      g = csi::ArrayGeometry::Custom(spec.custom_xy, &why);
      if (!g) {
        *error = "array.antenna_xy: " + why;
        return std::nullopt;
      }
      break;
    }
  }
  g->set_body_T_array(spec.body_T_array);
  return g;
}

bool MakePipelineOptions(const v1::DaemonConfig& config, PipelineOptions* out,
                         std::string* error) {
  PipelineOptions o;
  o.estimator = ToEstimatorOptions(config.estimator());
  o.frontend = ToFrontendOptions(config.frontend());

  const v1::ArrayConfig& a = config.array();
  switch (a.layout()) {
    case v1::ArrayConfig::LINEAR: o.array.layout = ArraySpec::Layout::kLinear; break;
    case v1::ArrayConfig::CUSTOM: o.array.layout = ArraySpec::Layout::kCustom; break;
    default: o.array.layout = ArraySpec::Layout::kSquare19mm; break;
  }
  o.array.num_antennas = static_cast<int>(std::min<uint32_t>(a.num_antennas(), 1024));
  o.array.linear_spacing_m = a.linear_spacing_m();
  if (a.antenna_xy_size() % 2 != 0) {
    *error = "array.antenna_xy must hold x, y pairs (an even count)";
    return false;
  }
  for (int i = 0; i + 1 < a.antenna_xy_size(); i += 2) {
    o.array.custom_xy.emplace_back(a.antenna_xy(i), a.antenna_xy(i + 1));
  }
  o.array.body_T_array = MountingTransform(a);
  if (!o.array.body_T_array.matrix().allFinite()) {
    *error = "array.mount_*: not finite";
    return false;
  }
  o.estimator.body_T_array = o.array.body_T_array;
  // Check the geometry now unless it needs the channel.
  const bool lazy = o.array.layout == ArraySpec::Layout::kLinear && o.array.linear_spacing_m <= 0;
  if (!lazy && !BuildArrayGeometry(o.array, 0, error)) return false;

  const std::string& cal_path = config.frontend().calibration_file();
  if (!cal_path.empty()) {
    csi::CalibrationLoad load = csi::LoadCalibration(cal_path);
    if (!load.calibration) {
      *error = "frontend.calibration_file: " + load.error;
      return false;
    }
    o.calibration = std::move(load.calibration);
  }
  const std::string why = csi::ValidateFrontendOptions(o.frontend);
  if (!why.empty()) {
    *error = "frontend: " + why;
    return false;
  }

  o.ordering.lateness_ns = SecondsToNs(config.limits().reorder_lateness_s());
  o.ordering.max_future_ns = SecondsToNs(config.limits().max_future_s());
  o.reorder_capacity = std::max<uint32_t>(1, config.limits().queue_capacity());
  o.emit_bearings = config.publish().publish_bearings();
  *out = std::move(o);
  return true;
}

}  // namespace viwid::daemon
