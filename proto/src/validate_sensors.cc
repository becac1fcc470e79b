// The validators of the three input messages (sensors.proto). Checks run in a
// fixed order, identity and enums first, so a message with several defects
// always reports the same reason.
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>

#include "viwid/io/validate.h"

namespace viwid::io {
namespace {

constexpr Validation kValid{};

// The sensor time has explicit presence (sensors.proto): absent is missing,
// 0 is a time like any other (logs that count from 0).
Validation CheckTimestamp(bool present, int64_t t_ns, const ValidationLimits& limits) {
  if (!present) return {Reason::kMissingField, "timestamp_ns"};
  if (t_ns < limits.min_timestamp_ns || t_ns >= limits.max_timestamp_ns) {
    return {Reason::kBadTimestamp, "timestamp_ns"};
  }
  return kValid;
}

// A required identifier (AP MAC) or an optional one ("" allowed).
Validation CheckIdentifier(const std::string& id, bool required, const char* field,
                           const ValidationLimits& limits) {
  if (!required && id.empty()) return kValid;
  if (!IsValidIdentifier(id, limits.max_identifier_chars)) return {Reason::kBadIdentifier, field};
  return kValid;
}

// RSSI: finite and within the physical range of WiFi receivers.
Validation CheckRssi(double dbm, const char* field, const ValidationLimits& limits) {
  if (!std::isfinite(dbm)) return {Reason::kNonFinite, field};
  if (dbm < limits.min_rssi_dbm || dbm > limits.max_rssi_dbm) return {Reason::kOutOfRange, field};
  return kValid;
}

// N of the CSI columns; on failure *result says why.
uint32_t SubcarrierCount(const v1::CsiPacket& msg, const ValidationLimits& limits,
                         Validation* result) {
  const uint32_t fft = FftSize(msg.bandwidth());
  if (msg.subcarrier_table() != v1::SUBCARRIER_TABLE_CUSTOM) {
    if (!msg.subcarrier_indices().empty()) {
      // Indices beside a standard table would be ambiguous: which one is meant?
      *result = {Reason::kBadDimensions, "subcarrier_indices"};
      return 0;
    }
    const uint32_t n = StandardTableSize(msg.subcarrier_table(), msg.bandwidth());
    if (n == 0) *result = {Reason::kBandwidthMismatch, "subcarrier_table"};
    return n;
  }
  const auto& indices = msg.subcarrier_indices();
  if (indices.empty() || static_cast<uint32_t>(indices.size()) > limits.max_subcarriers) {
    *result = {Reason::kBadDimensions, "subcarrier_indices"};
    return 0;
  }
  // Every index must be a bin of this bandwidth's FFT (|k| <= fft/2, where
  // +fft/2 aliases -fft/2 but some tools print it that way) and appear once.
  constexpr int kMaxHalf = 256;  // FftSize() <= 256
  const int half = static_cast<int>(fft / 2);
  std::array<bool, 2 * kMaxHalf + 1> seen{};
  for (int k : indices) {
    if (k < -half || k > half) {
      *result = {Reason::kBandwidthMismatch, "subcarrier_indices"};
      return 0;
    }
    bool& slot = seen[static_cast<size_t>(k + kMaxHalf)];
    if (slot) {
      *result = {Reason::kBadSubcarrierIndices, "subcarrier_indices"};
      return 0;
    }
    slot = true;
  }
  return static_cast<uint32_t>(indices.size());
}

// The CSI values themselves: present, the right count, finite, not all zero.
Validation CheckCsiValues(const v1::CsiPacket& msg, uint32_t n) {
  const auto& csi = msg.csi();
  if (csi.empty()) return {Reason::kEmptyCsi, "csi"};
  const uint64_t expected = 2ull * n * msg.num_rx() * msg.num_tx();
  if (static_cast<uint64_t>(csi.size()) != expected) return {Reason::kBadDimensions, "csi"};
  bool any_nonzero = false;
  for (float v : csi) {
    if (!std::isfinite(v)) return {Reason::kNonFinite, "csi"};
    any_nonzero = any_nonzero || v != 0.0f;
  }
  if (!any_nonzero) return {Reason::kAllZeroCsi, "csi"};
  return kValid;
}

// A 6x6 row-major covariance: empty, or symmetric positive semi-definite.
// Singular matrices are accepted (e.g. wheel odometry that reports 0 for the
// unobserved z); consumers floor the variances before inverting.
Validation CheckCovariance6(const google::protobuf::RepeatedField<double>& c, const char* field) {
  if (c.empty()) return kValid;
  if (c.size() != 36) return {Reason::kBadCovariance, field};
  for (double v : c) {
    if (!std::isfinite(v)) return {Reason::kBadCovariance, field};
  }
  using Matrix6d = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
  const Eigen::Map<const Matrix6d> m(c.data());
  const double scale = m.cwiseAbs().maxCoeff();
  if (scale == 0.0) return {Reason::kBadCovariance, field};  // zero = infinite information
  // Producers compute J P J^T in floating point; allow rounding-level asymmetry.
  constexpr double kRelTol = 1e-6;
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > kRelTol * scale) {
    return {Reason::kBadCovariance, field};
  }
  if ((m.diagonal().array() < 0.0).any()) return {Reason::kBadCovariance, field};
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (m + m.transpose()),
                                                    Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success || eig.eigenvalues().minCoeff() < -kRelTol * scale) {
    return {Reason::kBadCovariance, field};
  }
  return kValid;
}

}  // namespace

Validation ValidateCsiPacket(const v1::CsiPacket& msg, const ValidationLimits& limits) {
  Validation r = CheckTimestamp(msg.has_timestamp_ns(), msg.timestamp_ns(), limits);
  if (!r.ok()) return r;
  r = CheckIdentifier(msg.transmitter_mac(), true, "transmitter_mac", limits);
  if (!r.ok()) return r;
  r = CheckIdentifier(msg.receiver_id(), false, "receiver_id", limits);
  if (!r.ok()) return r;
  if (FftSize(msg.bandwidth()) == 0) return {Reason::kUnknownBandwidth, "bandwidth"};
  if (msg.subcarrier_table() == v1::SUBCARRIER_TABLE_UNSPECIFIED ||
      !v1::SubcarrierTable_IsValid(msg.subcarrier_table())) {
    return {Reason::kUnknownSubcarrierTable, "subcarrier_table"};
  }
  // The carrier: given directly, or derivable from the channel number.
  const double fc = msg.center_frequency_hz();
  if (!std::isfinite(fc)) return {Reason::kNonFinite, "center_frequency_hz"};
  if (fc < 0.0 || fc > limits.max_center_frequency_hz) {
    return {Reason::kOutOfRange, "center_frequency_hz"};
  }
  if (msg.channel() > limits.max_channel) return {Reason::kOutOfRange, "channel"};
  if (fc == 0.0 && msg.channel() == 0) return {Reason::kMissingField, "center_frequency_hz"};
  if (msg.num_rx() < 1 || msg.num_rx() > limits.max_rx) return {Reason::kBadDimensions, "num_rx"};
  if (msg.num_tx() < 1 || msg.num_tx() > limits.max_tx) return {Reason::kBadDimensions, "num_tx"};
  const uint32_t n = SubcarrierCount(msg, limits, &r);
  if (!r.ok()) return r;
  r = CheckCsiValues(msg, n);
  if (!r.ok()) return r;
  r = CheckRssi(msg.rssi_dbm(), "rssi_dbm", limits);
  if (!r.ok()) return r;
  const auto& per_antenna = msg.rssi_per_antenna_dbm();
  if (!per_antenna.empty() && static_cast<uint32_t>(per_antenna.size()) != msg.num_rx()) {
    return {Reason::kBadDimensions, "rssi_per_antenna_dbm"};
  }
  for (double dbm : per_antenna) {
    r = CheckRssi(dbm, "rssi_per_antenna_dbm", limits);
    if (!r.ok()) return r;
  }
  return kValid;
}

Validation ValidateBearing(const v1::Bearing& msg, const ValidationLimits& limits) {
  Validation r = CheckTimestamp(msg.has_timestamp_ns(), msg.timestamp_ns(), limits);
  if (!r.ok()) return r;
  r = CheckIdentifier(msg.ap_mac(), true, "ap_mac", limits);
  if (!r.ok()) return r;
  r = CheckIdentifier(msg.receiver_id(), false, "receiver_id", limits);
  if (!r.ok()) return r;
  // Any finite azimuth is accepted; consumers wrap it to (-pi, pi].
  if (!std::isfinite(msg.azimuth_rad())) return {Reason::kNonFinite, "azimuth_rad"};
  if (!std::isfinite(msg.sigma_rad())) return {Reason::kNonFinite, "sigma_rad"};
  if (msg.sigma_rad() < 0.0 || msg.sigma_rad() >= limits.max_sigma_rad) {
    return {Reason::kOutOfRange, "sigma_rad"};
  }
  r = CheckRssi(msg.rssi_dbm(), "rssi_dbm", limits);
  if (!r.ok()) return r;
  if (!std::isfinite(msg.quality())) return {Reason::kNonFinite, "quality"};
  if (msg.quality() < 0.0 || msg.quality() > 1.0) return {Reason::kOutOfRange, "quality"};
  return kValid;
}

Validation ValidateOdometry(const v1::Odometry& msg, const ValidationLimits& limits) {
  Validation r = CheckTimestamp(msg.has_timestamp_ns(), msg.timestamp_ns(), limits);
  if (!r.ok()) return r;
  // An absent position is the origin (proto3 semantics); an absent orientation
  // would be the zero quaternion, which is no rotation at all.
  if (!msg.has_pose()) return {Reason::kMissingField, "pose"};
  if (!msg.pose().has_orientation()) return {Reason::kMissingField, "pose.orientation"};
  const v1::Vector3& p = msg.pose().position();
  for (double v : {p.x(), p.y(), p.z()}) {
    if (!std::isfinite(v)) return {Reason::kNonFinite, "pose.position"};
    if (std::abs(v) >= limits.max_abs_position_m) return {Reason::kOutOfRange, "pose.position"};
  }
  const v1::Quaternion& q = msg.pose().orientation();
  for (double v : {q.x(), q.y(), q.z(), q.w()}) {
    if (!std::isfinite(v)) return {Reason::kNonFinite, "pose.orientation"};
  }
  const double norm = std::sqrt(q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w());
  if (!(std::abs(norm - 1.0) <= limits.quaternion_norm_tolerance)) {
    return {Reason::kNonUnitQuaternion, "pose.orientation"};
  }
  r = CheckCovariance6(msg.increment_covariance(), "increment_covariance");
  if (!r.ok()) return r;
  if (!v1::OdometrySource_IsValid(msg.source())) return {Reason::kUnknownEnum, "source"};
  r = CheckIdentifier(msg.frame_id(), false, "frame_id", limits);
  if (!r.ok()) return r;
  return CheckIdentifier(msg.child_frame_id(), false, "child_frame_id", limits);
}

}  // namespace viwid::io
