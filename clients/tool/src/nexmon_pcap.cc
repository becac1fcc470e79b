#include "viwid/tool/nexmon_pcap.h"

#include <pcap/pcap.h>

#include <algorithm>
#include <memory>

#include "viwid/tool/errors.h"
#include "viwid/tool/udp_payload.h"

namespace viwid::tool {
namespace {

struct PcapCloser {
  void operator()(pcap_t* p) const { pcap_close(p); }
};

}  // namespace

std::string NexmonPcapReport::Problems() const {
  std::string s;
  auto add = [&s](const char* what, uint64_t n) {
    if (n == 0) return;
    if (!s.empty()) s += ", ";
    s += std::to_string(n) + " " + what;
  };
  add("record(s) cut short by the capture's snap length", truncated);
  add("record(s) with malformed IPv4/UDP headers", malformed_ip);
  add("IPv4 fragment(s)", fragments);
  const NexmonCounts& c = counts;
  if (c.malformed_total() || c.unexpected_core || c.unexpected_stream || c.duplicate_frames ||
      c.incomplete_packets || c.inconsistent_packets || c.rejected_packets) {
    if (!s.empty()) s += "; ";
    s += c.Summary();
    if (!c.first_rejection.empty()) s += " (first rejection: " + c.first_rejection + ")";
  }
  if (read_error) {
    if (!s.empty()) s += "; ";
    s += "the capture ends in a damaged record: " + read_error_message;
  }
  return s;
}

std::vector<v1::CsiPacket> ReadNexmonPcap(const std::string& path, const NexmonPcapOptions& o,
                                          NexmonPcapReport* report) {
  char err[PCAP_ERRBUF_SIZE] = {0};
  std::unique_ptr<pcap_t, PcapCloser> pcap(
      pcap_open_offline_with_tstamp_precision(path.c_str(), PCAP_TSTAMP_PRECISION_NANO, err));
  if (!pcap) throw InputError(path + ": " + err);
  NexmonPcapReport rep;
  rep.link_type = pcap_datalink(pcap.get());
  if (!IsSupportedLinkType(rep.link_type)) {
    const char* name = pcap_datalink_val_to_name(rep.link_type);
    throw InputError(path + ": link type " + std::to_string(rep.link_type) + " (" +
                     (name ? name : "unknown") +
                     ") is not supported; capture on the interface nexmon_csi sends on "
                     "(Ethernet, Linux cooked or raw IP)");
  }
  NexmonAssembler assembler(o.assembly);
  std::vector<v1::CsiPacket> out;
  pcap_pkthdr* header = nullptr;
  const u_char* data = nullptr;
  int r = 0;
  while ((r = pcap_next_ex(pcap.get(), &header, &data)) == 1) {
    ++rep.records;
    const uint8_t* payload = nullptr;
    size_t size = 0;
    switch (FindUdpPayload(rep.link_type, data, header->caplen, o.udp_port, &payload, &size)) {
      case UdpPayloadResult::kPayload:
        break;
      case UdpPayloadResult::kOtherTraffic:
        ++rep.other_traffic;
        continue;
      case UdpPayloadResult::kTruncated:
        ++rep.truncated;
        continue;
      case UdpPayloadResult::kMalformed:
        ++rep.malformed_ip;
        continue;
      case UdpPayloadResult::kFragment:
        ++rep.fragments;
        continue;
    }
    // PCAP_TSTAMP_PRECISION_NANO: tv_usec holds nanoseconds.
    const int64_t t_ns = static_cast<int64_t>(header->ts.tv_sec) * 1'000'000'000 +
                         static_cast<int64_t>(header->ts.tv_usec);
    assembler.AddPayload(payload, size, t_ns, o.chip, &out);
  }
  if (r == PCAP_ERROR) {
    rep.read_error = true;
    rep.read_error_message = pcap_geterr(pcap.get());
  }
  assembler.Flush();
  rep.counts = assembler.counts();
  for (size_t i = 1; i < out.size(); ++i) {
    if (out[i].timestamp_ns() < out[i - 1].timestamp_ns()) ++rep.out_of_order;
  }
  std::stable_sort(out.begin(), out.end(), [](const v1::CsiPacket& a, const v1::CsiPacket& b) {
    return a.timestamp_ns() < b.timestamp_ns();
  });
  if (report) *report = rep;
  return out;
}

}  // namespace viwid::tool
