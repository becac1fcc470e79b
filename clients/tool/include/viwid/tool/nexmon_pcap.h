// `viwid import --nexmon-pcap`: a tcpdump capture of nexmon_csi's UDP frames
// (e.g. `tcpdump -i wlan0 -w F.pcap dst port 5500`) -> CsiPackets, read with
// libpcap (pcap and pcapng, any link type of udp_payload.h). The packets'
// times are the capture's, in nanoseconds.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "viwid/tool/nexmon_assembler.h"
#include "viwid/v1/sensors.pb.h"

namespace viwid::tool {

struct NexmonPcapOptions {
  NexmonAssemblyOptions assembly;
  NexmonChip chip = NexmonChip::kAuto;  // the CSI format; kAuto = the frames' chip field
  uint16_t udp_port = 5500;             // nexmon_csi's destination port
};

struct NexmonPcapReport {
  uint64_t records = 0;         // pcap records read
  uint64_t other_traffic = 0;   // not IPv4/UDP to the port (skipped, not an error)
  uint64_t truncated = 0;       // records cut short by the snap length
  uint64_t malformed_ip = 0;    // contradictory IPv4/UDP headers
  uint64_t fragments = 0;       // IPv4 fragments
  uint64_t out_of_order = 0;    // packets whose time was below the previous one (sorted)
  int link_type = 0;
  NexmonCounts counts;          // frames -> packets
  bool read_error = false;      // the file ends in a damaged record (what came before is kept)
  std::string read_error_message;

  // What the user should hear about: "" if nothing went wrong.
  std::string Problems() const;
};

// Reads the whole capture. Throws InputError naming the file when it cannot
// be opened, is not a capture, or has a link type this reader does not know.
// Every per-record problem is counted in *report, never thrown.
std::vector<v1::CsiPacket> ReadNexmonPcap(const std::string& path, const NexmonPcapOptions& options,
                                          NexmonPcapReport* report = nullptr);

}  // namespace viwid::tool
