#include "viwid/daemon/zap_protocol.h"

namespace viwid::daemon {
namespace {

constexpr const char* kZapVersion = "1.0";

ZapDecision Deny(ZapDecision d, ZapDecision::Outcome outcome, const std::string& request_id,
                 const std::string& why) {
  d.outcome = outcome;
  d.why = why;
  d.reply = {kZapVersion, request_id, "400", why, "", ""};
  return d;
}

}  // namespace

ZapDecision DecideZap(const std::vector<std::string>& request, const io::AllowedClientKeys& keys) {
  ZapDecision d;
  using O = ZapDecision::Outcome;
  // The request id is echoed whenever there is one, so that libzmq can match
  // even a denial to its request.
  const std::string request_id = request.size() > 1 ? request[1] : "";
  if (request.size() < 6) return Deny(d, O::kBadRequest, request_id, "malformed ZAP request");
  if (request[0] != kZapVersion) {
    return Deny(d, O::kBadRequest, request_id, "unsupported ZAP version");
  }
  d.address = request[3];
  if (request[2] != kZapDomain) return Deny(d, O::kBadRequest, request_id, "unknown ZAP domain");
  if (request[5] != "CURVE") return Deny(d, O::kNotCurve, request_id, "only CURVE is allowed");
  if (request.size() != 7 || request[6].size() != 32) {
    return Deny(d, O::kBadRequest, request_id, "malformed CURVE credentials");
  }
  d.client_key = io::Z85EncodeKey(request[6]);
  const auto it = keys.name_by_key.find(d.client_key);
  if (it == keys.name_by_key.end()) {
    return Deny(d, O::kUnknownKey, request_id, "client key not allowed");
  }
  d.outcome = O::kAllowed;
  d.client_name = it->second;
  d.reply = {kZapVersion, request_id, "200", "OK", it->second, ""};
  return d;
}

const char* DenialCounter(ZapDecision::Outcome outcome) {
  switch (outcome) {
    case ZapDecision::Outcome::kUnknownKey:
      return "auth/unknown_key";
    case ZapDecision::Outcome::kNotCurve:
      return "auth/not_curve";
    case ZapDecision::Outcome::kBadRequest:
      return "auth/bad_zap_request";
    case ZapDecision::Outcome::kAllowed:
      break;
  }
  return "";
}

}  // namespace viwid::daemon
