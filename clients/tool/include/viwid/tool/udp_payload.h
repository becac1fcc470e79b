// The UDP payload inside one captured link-layer frame (pcap record), for
// the link types tcpdump writes on the machines nexmon_csi runs on. Pure
// byte parsing, no libpcap: the numbers are pcap's link types.
//
//   1    Ethernet (DLT_EN10MB), with up to two 802.1Q/802.1ad VLAN tags
//   113  Linux cooked capture v1 (DLT_LINUX_SLL, `tcpdump -i any`)
//   276  Linux cooked capture v2 (DLT_LINUX_SLL2)
//   12, 14, 101  raw IP (DLT_RAW's values on Linux/BSD and LINKTYPE_RAW)
//   228  raw IPv4 (DLT_IPV4)
//
// Only IPv4 carries nexmon_csi's frames (10.10.10.10 -> 255.255.255.255); the
// payload is cut to the UDP header's length (no Ethernet padding or FCS).
#pragma once

#include <cstddef>
#include <cstdint>

namespace viwid::tool {

enum class UdpPayloadResult {
  kPayload,       // *payload / *size set
  kOtherTraffic,  // not IPv4/UDP to the port (ARP, IPv6, TCP, another port, ...): not an error
  kTruncated,     // the capture holds less than the headers say (snap length too small)
  kMalformed,     // IPv4/UDP headers that contradict themselves
  kFragment,      // an IPv4 fragment (nexmon frames fit one datagram)
};

// True if this reader knows the link type.
bool IsSupportedLinkType(int link_type);

// `data`/`caplen`: the captured bytes of one record.
UdpPayloadResult FindUdpPayload(int link_type, const uint8_t* data, size_t caplen,
                                uint16_t udp_port, const uint8_t** payload, size_t* size);

}  // namespace viwid::tool
