// The ZAP (ZeroMQ Authentication Protocol, RFC 27) decision of viwidd: one
// request in, one reply out, no sockets. The daemon's ZAP handler thread
// (daemon/src/zap_handler.cc) feeds it the frames of each request libzmq sends
// for a connecting CURVE client.
#pragma once

#include <string>
#include <vector>

#include "viwid/io/curve_keys.h"

namespace viwid::daemon {

// The ZAP domain viwidd sets on its CURVE sockets; requests for any other
// domain are denied.
inline constexpr const char* kZapDomain = "viwid";
inline constexpr const char* kZapEndpoint = "inproc://zeromq.zap.01";

struct ZapDecision {
  enum class Outcome { kAllowed, kUnknownKey, kNotCurve, kBadRequest };
  Outcome outcome = Outcome::kBadRequest;
  // The reply frames: version "1.0", request id, status code ("200" allowed,
  // "400" everything else), status text, user id (the client's key file name
  // when allowed), metadata (empty).
  std::vector<std::string> reply;
  std::string client_name;  // kAllowed: the key file's name without ".key"
  std::string client_key;   // the client's public key (Z85), when the request carried one
  std::string address;      // the peer's IP address, as libzmq reports it
  std::string why;          // kBadRequest / kNotCurve: what was wrong
};

// Request frames (RFC 27): version "1.0", request id, domain, address,
// routing id, mechanism, then the credentials: for CURVE exactly one frame
// with the client's 32-byte public key. Anything else is denied.
ZapDecision DecideZap(const std::vector<std::string>& request, const io::AllowedClientKeys& keys);

// Counter name (Status.rejected) of a denial, e.g. "auth/unknown_key"; "" for kAllowed.
const char* DenialCounter(ZapDecision::Outcome outcome);

}  // namespace viwid::daemon
