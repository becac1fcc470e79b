#include "viwid/csi/types.h"

namespace viwid::csi {

const char* ToString(PacketResult r) {
  switch (r) {
    case PacketResult::kAccepted: return "accepted";
    case PacketResult::kLowRssi: return "low_rssi";
    case PacketResult::kBadDimensions: return "bad_dimensions";
    case PacketResult::kEmpty: return "empty";
    case PacketResult::kAllZero: return "all_zero";
    case PacketResult::kNonFinite: return "non_finite";
    case PacketResult::kUnknownBandwidth: return "unknown_bandwidth";
    case PacketResult::kUnknownChannel: return "unknown_channel";
    case PacketResult::kTimestampNotIncreasing: return "timestamp_not_increasing";
    case PacketResult::kTooManyTransmitters: return "too_many_transmitters";
  }
  return "unknown";
}

}  // namespace viwid::csi
