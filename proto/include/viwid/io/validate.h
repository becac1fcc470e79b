// Validators for untrusted input (DESIGN §8). Every message that arrives on the
// daemon's input socket or from a recording passes through one of these before
// it reaches a core library. Each returns a Reason with a stable snake_case
// name (ToString) that the daemon uses in Status.rejected as "<kind>/<reason>",
// plus the offending field for logs.
//
// The checks are per message only. Ordering checks that need state (late
// messages, timestamps far ahead of the newest accepted one) are the daemon's.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "viwid/v1/envelope.pb.h"
#include "viwid/v1/sensors.pb.h"

namespace viwid::io {

// Why a message was rejected. Names are part of the status API: append new
// values, never rename or renumber.
enum class Reason {
  kOk = 0,
  kParseError,              // bytes are not a serialized Envelope
  kTooLarge,                // more bytes than the configured limit
  kMissingField,            // required part absent (payload, time, pose, orientation, frequency)
  kOutputPayload,           // an output message (pose, map, ...) sent to the input socket
  kNonFinite,               // NaN or infinity in a numeric field
  kNonUnitQuaternion,       // | |q| - 1 | above the tolerance (or q = 0)
  kBadDimensions,           // counts out of range or inconsistent with each other
  kEmptyCsi,                // no CSI values at all
  kAllZeroCsi,              // every CSI value is zero: no channel information
  kUnknownBandwidth,        // BANDWIDTH_UNSPECIFIED or a value this build doesn't know
  kUnknownSubcarrierTable,  // SUBCARRIER_TABLE_UNSPECIFIED or unknown
  kBandwidthMismatch,       // subcarrier table or indices don't fit the bandwidth
  kBadSubcarrierIndices,    // custom indices repeated or beyond the FFT size
  kBadIdentifier,           // MAC / receiver / frame id not 1..64 printable ASCII
  kBadTimestamp,            // timestamp_ns < 0 or after the year 2200
  kUnknownEnum,             // another enum field holds a value this build doesn't know
  kBadCovariance,           // size not 0/36, non-finite, asymmetric or not PSD
  kOutOfRange,              // a finite value outside its physical range (RSSI, sigma, ...)
};

// Every Reason, in declaration order (for pre-registering counters).
inline constexpr std::array<Reason, 19> kAllReasons = {
    Reason::kOk,
    Reason::kParseError,
    Reason::kTooLarge,
    Reason::kMissingField,
    Reason::kOutputPayload,
    Reason::kNonFinite,
    Reason::kNonUnitQuaternion,
    Reason::kBadDimensions,
    Reason::kEmptyCsi,
    Reason::kAllZeroCsi,
    Reason::kUnknownBandwidth,
    Reason::kUnknownSubcarrierTable,
    Reason::kBandwidthMismatch,
    Reason::kBadSubcarrierIndices,
    Reason::kBadIdentifier,
    Reason::kBadTimestamp,
    Reason::kUnknownEnum,
    Reason::kBadCovariance,
    Reason::kOutOfRange,
};

// Stable snake_case name: "ok", "parse_error", "too_large", "non_finite", ...
const char* ToString(Reason reason);

// The outcome of a validation. `field` names the offending field (a string
// literal, so a rejection never allocates); it is "" when ok.
struct Validation {
  Reason reason = Reason::kOk;
  const char* field = "";

  bool ok() const { return reason == Reason::kOk; }
};

// Bounds applied by the validators. The defaults are the documented limits of
// the wire API (sensors.proto); tests and tools may tighten them.
struct ValidationLimits {
  uint32_t max_rx = 16;  // receive antennas M
  uint32_t max_tx = 8;   // transmit streams S
  // Subcarriers N of a custom index list (512 = every bin of a 160 MHz FFT);
  // indices must lie in [-max_subcarriers/2, max_subcarriers/2].
  uint32_t max_subcarriers = 512;
  size_t max_identifier_chars = 64;
  // Sensor time window: [the epoch, 2200-01-01T00:00:00Z). 0 is valid (logs
  // that count from 0); a missing timestamp is kMissingField, not time 0.
  int64_t min_timestamp_ns = 0;
  int64_t max_timestamp_ns = INT64_C(7258118400) * INT64_C(1000000000);
  double quaternion_norm_tolerance = 1e-3;  // accepted: | |q| - 1 | <= this
  double max_abs_position_m = 1e6;          // each coordinate
  double min_rssi_dbm = -150.0;
  double max_rssi_dbm = 30.0;
  double max_sigma_rad = 3.14159265358979323846;  // sigma_rad in [0, pi)
  double max_center_frequency_hz = 1e11;          // 0 = derive from channel
  uint32_t max_channel = 255;                     // 802.11 channel numbers fit a byte
};

// Number of subcarriers of a standard table (the column count N of the CSI).
// These are sizes only; the index lists themselves belong to csi_frontend.
//   VHT20 data tones  52: -28..28 minus 0, +-7, +-21
//   VHT40 data tones 108: -58..58 minus -1..1, +-11, +-25, +-53
//   VHT80 data tones 234: -122..122 minus -1..1, +-11, +-39, +-75, +-103
//   FULL_FFT: every bin of the 64 / 128 / 256-point FFT of 20 / 40 / 80 MHz.
inline constexpr uint32_t kVht20DataTones = 52;
inline constexpr uint32_t kVht40DataTones = 108;
inline constexpr uint32_t kVht80DataTones = 234;
// FFT size of a bandwidth (64, 128, 256), or 0 for an unknown bandwidth.
uint32_t FftSize(v1::Bandwidth bandwidth);
// N of a standard table at a bandwidth; 0 for CUSTOM, unknown tables, or a
// table that does not exist at that bandwidth (e.g. VHT80 data tones at 20 MHz).
uint32_t StandardTableSize(v1::SubcarrierTable table, v1::Bandwidth bandwidth);

// True if `id` is 1..max_chars printable ASCII (0x20..0x7e) other than ','
// with no leading or trailing space. Used for MACs, receiver ids and frame
// ids. The comma is refused because ids are written unquoted as CSV fields
// (AP map exports, bearings CSV), where it would shift every column.
bool IsValidIdentifier(std::string_view id, size_t max_chars);

Validation ValidateCsiPacket(const v1::CsiPacket& msg, const ValidationLimits& limits = {});
Validation ValidateBearing(const v1::Bearing& msg, const ValidationLimits& limits = {});
Validation ValidateOdometry(const v1::Odometry& msg, const ValidationLimits& limits = {});

// Validates an envelope arriving on the INPUT path: exactly one input payload
// (csi, bearing or odometry), which must itself be valid. Output payloads
// (pose, map_to_odom, ap_map) are rejected with kOutputPayload; an empty
// envelope with kMissingField.
Validation ValidateEnvelope(const v1::Envelope& msg, const ValidationLimits& limits = {});

// The name of the envelope's payload as used in status keys: "csi", "bearing",
// "odometry", "pose", "map_to_odom", "ap_map", or "envelope" when it has none.
const char* PayloadKind(const v1::Envelope& msg);

// Parses `size` bytes into *out. Returns kTooLarge (without parsing) when size
// exceeds max_bytes, kParseError when the bytes are not an Envelope, kOk
// otherwise. Does not validate the content: call ValidateEnvelope next.
// Note: protobuf itself logs an ERROR line for every string field with
// invalid UTF-8 it refuses; a daemon facing untrusted input should install a
// rate-limited google::protobuf::SetLogHandler.
Reason ParseEnvelope(const void* data, size_t size, size_t max_bytes, v1::Envelope* out);

}  // namespace viwid::io
