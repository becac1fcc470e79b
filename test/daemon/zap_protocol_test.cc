// The ZAP decision (RFC 27) on hand-made requests: the frames libzmq sends for
// a CURVE client, and every way a request can be wrong. The end-to-end path
// with real sockets is daemon_curve_test.cc.
#include "viwid/daemon/zap_protocol.h"

#include <gtest/gtest.h>

namespace viwid::daemon {
namespace {

using O = ZapDecision::Outcome;

// ZeroMQ RFC 32: these 8 bytes are "HelloWorld" in Z85.
const std::string kEight = "\x86\x4F\xD2\x6F\xB5\x59\xF7\x5B";
const std::string kKeyBytes = kEight + kEight + kEight + kEight;
const std::string kKeyZ85 = "HelloWorldHelloWorldHelloWorldHelloWorld";

io::AllowedClientKeys Allowed() {
  io::AllowedClientKeys k;
  k.name_by_key[kKeyZ85] = "base";
  return k;
}

std::vector<std::string> CurveRequest(const std::string& key_bytes) {
  return {"1.0", "req-7", kZapDomain, "192.168.10.5", "", "CURVE", key_bytes};
}

void ExpectReply(const ZapDecision& d, const std::string& request_id, const std::string& code) {
  ASSERT_EQ(d.reply.size(), 6u);
  EXPECT_EQ(d.reply[0], "1.0");
  EXPECT_EQ(d.reply[1], request_id);
  EXPECT_EQ(d.reply[2], code);
  EXPECT_EQ(d.reply[5], "");  // no metadata
}

TEST(ZapProtocol, AllowedKeyGets200WithItsNameAsUserId) {
  const ZapDecision d = DecideZap(CurveRequest(kKeyBytes), Allowed());
  EXPECT_EQ(d.outcome, O::kAllowed);
  ExpectReply(d, "req-7", "200");
  EXPECT_EQ(d.reply[4], "base");
  EXPECT_EQ(d.client_name, "base");
  EXPECT_EQ(d.client_key, kKeyZ85);
  EXPECT_EQ(d.address, "192.168.10.5");
  EXPECT_STREQ(DenialCounter(d.outcome), "");
}

TEST(ZapProtocol, UnknownKeyGets400) {
  std::string other = kKeyBytes;
  other[31] ^= 1;
  const ZapDecision d = DecideZap(CurveRequest(other), Allowed());
  EXPECT_EQ(d.outcome, O::kUnknownKey);
  ExpectReply(d, "req-7", "400");
  EXPECT_EQ(d.reply[4], "");
  EXPECT_STREQ(DenialCounter(d.outcome), "auth/unknown_key");
  // No keys at all: nobody.
  EXPECT_EQ(DecideZap(CurveRequest(kKeyBytes), io::AllowedClientKeys()).outcome, O::kUnknownKey);
}

TEST(ZapProtocol, EveryMalformedRequestIsDenied) {
  auto with = [](size_t frame, const std::string& value) {
    auto r = CurveRequest(kKeyBytes);
    r[frame] = value;
    return r;
  };
  auto extra = CurveRequest(kKeyBytes);
  extra.push_back("more");
  const std::vector<std::vector<std::string>> bad = {
      with(0, "2.0"),                                  // version
      with(0, ""),                                     //
      with(2, "other"),                                // not our domain
      with(6, kKeyBytes.substr(0, 31)),                // short key
      with(6, kKeyBytes + "x"),                        // long key
      with(6, kKeyZ85),                                // Z85 text instead of the 32 bytes
      extra,                                           // one credential frame only
      {"1.0", "req-7", kZapDomain, "a", "", "CURVE"},  // no credentials
      {"1.0", "req-7", kZapDomain},                    // truncated
  };
  for (const auto& r : bad) {
    const ZapDecision d = DecideZap(r, Allowed());
    EXPECT_EQ(d.outcome, O::kBadRequest) << r.size() << " frames, version " << r[0];
    ExpectReply(d, "req-7", "400");
    EXPECT_STREQ(DenialCounter(d.outcome), "auth/bad_zap_request");
  }
  // Nothing to echo: the reply still has the right shape.
  ExpectReply(DecideZap({}, Allowed()), "", "400");
  ExpectReply(DecideZap({"1.0"}, Allowed()), "", "400");
}

TEST(ZapProtocol, OtherMechanismsAreDenied) {
  const std::vector<std::vector<std::string>> requests = {
      {"1.0", "1", kZapDomain, "a", "", "NULL"},
      {"1.0", "1", kZapDomain, "a", "", "PLAIN", "user", "password"},
      {"1.0", "1", kZapDomain, "a", "", "curve", kKeyBytes},  // mechanisms are upper case
  };
  for (const auto& r : requests) {
    const ZapDecision d = DecideZap(r, Allowed());
    EXPECT_EQ(d.outcome, O::kNotCurve) << r[5];
    ExpectReply(d, "1", "400");
    EXPECT_STREQ(DenialCounter(d.outcome), "auth/not_curve");
  }
}

}  // namespace
}  // namespace viwid::daemon
