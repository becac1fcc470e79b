// nexmon_csi frames as `viwid import --nexmon-pcap` and `viwid nexmon` read
// them: the UDP payload finder over every supported link type, the frame
// decoder and the per-core assembly.
//
// Input: [options][uint16 length][bytes][uint16 length][bytes]... Options
// bits 0..1: the chip (auto, 43455c0, 4358, 4366c0); bit 2: cores 0x3
// instead of 0xf; bit 3: records are link-layer frames (through
// FindUdpPayload, link type from bits 4..6) instead of UDP payloads. Each
// record arrives 1 ms after the previous one.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "quiet_logs.h"
#include "viwid/tool/nexmon_assembler.h"
#include "viwid/tool/udp_payload.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  viwid::fuzz::SilenceProtobufLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace viwid::tool;
  if (size < 1) return 0;
  const uint8_t options = data[0];
  static constexpr NexmonChip kChips[] = {NexmonChip::kAuto, NexmonChip::kBcm43455c0,
                                          NexmonChip::kBcm4358, NexmonChip::kBcm4366c0};
  static constexpr int kLinks[] = {1, 113, 276, 12, 101, 228, 1, 113};
  const NexmonChip chip = kChips[options & 3];
  NexmonAssemblyOptions o;
  o.core_mask = (options & 4) ? 0x3 : 0xf;
  o.max_open_groups = 8;
  NexmonAssembler assembler(o);
  std::vector<viwid::v1::CsiPacket> out;
  size_t at = 1;
  int64_t t = 0;
  while (at + 2 <= size) {
    const size_t len = std::min<size_t>(static_cast<size_t>(data[at] | (data[at + 1] << 8)),
                                        size - at - 2);
    const uint8_t* record = data + at + 2;
    at += 2 + len;
    t += 1'000'000;
    const uint8_t* payload = record;
    size_t payload_size = len;
    if ((options & 8) && FindUdpPayload(kLinks[(options >> 4) & 7], record, len, 5500, &payload,
                                        &payload_size) != UdpPayloadResult::kPayload) {
      continue;
    }
    assembler.AddPayload(payload, payload_size, t, chip, &out);
  }
  assembler.Flush();
  (void)assembler.counts().Summary();
  return 0;
}
