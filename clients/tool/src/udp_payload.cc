#include "viwid/tool/udp_payload.h"

namespace viwid::tool {
namespace {

constexpr uint16_t kEtherTypeIpv4 = 0x0800;
constexpr uint16_t kEtherTypeVlan = 0x8100;
constexpr uint16_t kEtherTypeQinQ = 0x88a8;

uint16_t LoadBe16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

UdpPayloadResult Ipv4Udp(const uint8_t* ip, size_t len, uint16_t port, const uint8_t** payload,
                         size_t* size) {
  if (len < 1) return UdpPayloadResult::kTruncated;
  if ((ip[0] >> 4) != 4) return UdpPayloadResult::kOtherTraffic;  // IPv6 or not IP
  if (len < 20) return UdpPayloadResult::kTruncated;
  const size_t header = static_cast<size_t>(ip[0] & 0x0f) * 4;
  const size_t total = LoadBe16(ip + 2);
  if (header < 20 || total < header) return UdpPayloadResult::kMalformed;
  if (ip[9] != 17) return UdpPayloadResult::kOtherTraffic;  // not UDP
  const uint16_t fragment = LoadBe16(ip + 6);
  if ((fragment & 0x3fff) != 0) return UdpPayloadResult::kFragment;  // MF or an offset
  if (len < total) return UdpPayloadResult::kTruncated;
  if (total - header < 8) return UdpPayloadResult::kMalformed;
  const uint8_t* udp = ip + header;
  if (LoadBe16(udp + 2) != port) return UdpPayloadResult::kOtherTraffic;
  const size_t udp_len = LoadBe16(udp + 4);
  if (udp_len < 8 || udp_len > total - header) return UdpPayloadResult::kMalformed;
  *payload = udp + 8;
  *size = udp_len - 8;
  return UdpPayloadResult::kPayload;
}

// Ethernet-style EtherType dispatch after the link header.
UdpPayloadResult ByEtherType(uint16_t type, const uint8_t* p, size_t len, uint16_t port,
                             const uint8_t** payload, size_t* size) {
  for (int tags = 0; (type == kEtherTypeVlan || type == kEtherTypeQinQ) && tags < 2; ++tags) {
    if (len < 4) return UdpPayloadResult::kTruncated;
    type = LoadBe16(p + 2);
    p += 4;
    len -= 4;
  }
  if (type != kEtherTypeIpv4) return UdpPayloadResult::kOtherTraffic;
  return Ipv4Udp(p, len, port, payload, size);
}

}  // namespace

bool IsSupportedLinkType(int t) {
  return t == 1 || t == 113 || t == 276 || t == 12 || t == 14 || t == 101 || t == 228;
}

UdpPayloadResult FindUdpPayload(int link_type, const uint8_t* data, size_t caplen, uint16_t port,
                                const uint8_t** payload, size_t* size) {
  switch (link_type) {
    case 1:  // dst MAC, src MAC, EtherType
      if (caplen < 14) return UdpPayloadResult::kTruncated;
      return ByEtherType(LoadBe16(data + 12), data + 14, caplen - 14, port, payload, size);
    case 113:  // packet type, ARPHRD, address length, 8 address bytes, protocol
      if (caplen < 16) return UdpPayloadResult::kTruncated;
      return ByEtherType(LoadBe16(data + 14), data + 16, caplen - 16, port, payload, size);
    case 276:  // protocol, reserved, interface index, ARPHRD, type, address length, 8 bytes
      if (caplen < 20) return UdpPayloadResult::kTruncated;
      return ByEtherType(LoadBe16(data), data + 20, caplen - 20, port, payload, size);
    case 12:
    case 14:
    case 101:
    case 228:
      return Ipv4Udp(data, caplen, port, payload, size);
    default:
      return UdpPayloadResult::kOtherTraffic;
  }
}

}  // namespace viwid::tool
