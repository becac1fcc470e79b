// Reason names, table sizes, identifiers, and the envelope-level checks.
// The per-sensor validators are in validate_sensors.cc.
#include "viwid/io/validate.h"

#include <climits>

namespace viwid::io {

const char* ToString(Reason reason) {
  switch (reason) {
    case Reason::kOk:
      return "ok";
    case Reason::kParseError:
      return "parse_error";
    case Reason::kTooLarge:
      return "too_large";
    case Reason::kMissingField:
      return "missing_field";
    case Reason::kOutputPayload:
      return "output_payload";
    case Reason::kNonFinite:
      return "non_finite";
    case Reason::kNonUnitQuaternion:
      return "non_unit_quaternion";
    case Reason::kBadDimensions:
      return "bad_dimensions";
    case Reason::kEmptyCsi:
      return "empty_csi";
    case Reason::kAllZeroCsi:
      return "all_zero_csi";
    case Reason::kUnknownBandwidth:
      return "unknown_bandwidth";
    case Reason::kUnknownSubcarrierTable:
      return "unknown_subcarrier_table";
    case Reason::kBandwidthMismatch:
      return "bandwidth_mismatch";
    case Reason::kBadSubcarrierIndices:
      return "bad_subcarrier_indices";
    case Reason::kBadIdentifier:
      return "bad_identifier";
    case Reason::kBadTimestamp:
      return "bad_timestamp";
    case Reason::kUnknownEnum:
      return "unknown_enum";
    case Reason::kBadCovariance:
      return "bad_covariance";
    case Reason::kOutOfRange:
      return "out_of_range";
  }
  // Only reachable through a cast of an out-of-range integer.
  return "unknown_reason";
}

uint32_t FftSize(v1::Bandwidth bandwidth) {
  switch (bandwidth) {
    case v1::BANDWIDTH_20MHZ:
      return 64;
    case v1::BANDWIDTH_40MHZ:
      return 128;
    case v1::BANDWIDTH_80MHZ:
      return 256;
    default:
      return 0;
  }
}

uint32_t StandardTableSize(v1::SubcarrierTable table, v1::Bandwidth bandwidth) {
  // A data-tone table exists only at its own bandwidth: its indices reach
  // beyond the FFT of a narrower channel, and a wider channel has more tones.
  switch (table) {
    case v1::SUBCARRIER_TABLE_VHT20_DATA:
      return bandwidth == v1::BANDWIDTH_20MHZ ? kVht20DataTones : 0;
    case v1::SUBCARRIER_TABLE_VHT40_DATA:
      return bandwidth == v1::BANDWIDTH_40MHZ ? kVht40DataTones : 0;
    case v1::SUBCARRIER_TABLE_VHT80_DATA:
      return bandwidth == v1::BANDWIDTH_80MHZ ? kVht80DataTones : 0;
    case v1::SUBCARRIER_TABLE_FULL_FFT:
      return FftSize(bandwidth);
    default:
      return 0;
  }
}

bool IsValidIdentifier(std::string_view id, size_t max_chars) {
  if (id.empty() || id.size() > max_chars) return false;
  if (id.front() == ' ' || id.back() == ' ') return false;
  for (char c : id) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u > 0x7e) return false;
    if (c == ',') return false;  // ids are CSV fields in exports (ap_id,x,y,z)
  }
  return true;
}

Validation ValidateEnvelope(const v1::Envelope& msg, const ValidationLimits& limits) {
  switch (msg.payload_case()) {
    case v1::Envelope::kCsi:
      return ValidateCsiPacket(msg.csi(), limits);
    case v1::Envelope::kBearing:
      return ValidateBearing(msg.bearing(), limits);
    case v1::Envelope::kOdometry:
      return ValidateOdometry(msg.odometry(), limits);
    case v1::Envelope::kPose:
    case v1::Envelope::kMapToOdom:
    case v1::Envelope::kApMap:
      return {Reason::kOutputPayload, "payload"};
    case v1::Envelope::PAYLOAD_NOT_SET:
      break;
  }
  return {Reason::kMissingField, "payload"};
}

const char* PayloadKind(const v1::Envelope& msg) {
  switch (msg.payload_case()) {
    case v1::Envelope::kCsi:
      return "csi";
    case v1::Envelope::kBearing:
      return "bearing";
    case v1::Envelope::kOdometry:
      return "odometry";
    case v1::Envelope::kPose:
      return "pose";
    case v1::Envelope::kMapToOdom:
      return "map_to_odom";
    case v1::Envelope::kApMap:
      return "ap_map";
    case v1::Envelope::PAYLOAD_NOT_SET:
      break;
  }
  return "envelope";
}

Reason ParseEnvelope(const void* data, size_t size, size_t max_bytes, v1::Envelope* out) {
  out->Clear();
  // ParseFromArray takes an int; the size check also keeps it in range.
  if (size > max_bytes || size > static_cast<size_t>(INT_MAX)) return Reason::kTooLarge;
  if (size > 0 && data == nullptr) return Reason::kParseError;
  if (!out->ParseFromArray(data, static_cast<int>(size))) {
    out->Clear();
    return Reason::kParseError;
  }
  return Reason::kOk;
}

}  // namespace viwid::io
