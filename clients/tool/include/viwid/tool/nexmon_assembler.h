// nexmon_csi frames -> multi-antenna viwid.v1.CsiPackets.
//
// The extractor sends one UDP frame per configured core x spatial stream of
// each received WiFi packet (makecsiparams -C coremask -N nssmask); the
// frames of one packet share the source MAC and the sequence control field
// and arrive back to back. The assembler groups them by (MAC, sequence) and
// emits one CsiPacket once every core and stream of the masks is there:
// antenna m = the m-th core set in core_mask (core 0 -> antenna 0 with
// 0xf), tx stream s = the s-th stream set in stream_mask. The packet's time
// is its first frame's.
//
// Bounded: at most max_open_groups groups wait at once (a new one pushes the
// oldest out) and a group older than max_group_span_ns (by the frames'
// times) is given up; both count as incomplete, as do the groups still open
// at Flush(). Frames from cores or streams outside the masks, a second frame
// for a filled slot, and groups whose frames disagree on chanspec or chip
// are counted and dropped. Nothing here throws on input.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "viwid/tool/nexmon_frame.h"
#include "viwid/v1/sensors.pb.h"

namespace viwid::tool {

struct NexmonAssemblyOptions {
  uint8_t core_mask = 0x0f;    // as makecsiparams -C: cores 0..3 (RT-AC86U, four antennas)
  uint8_t stream_mask = 0x01;  // as makecsiparams -N: spatial stream 0
  std::string ap_id;           // "" = the frame's MAC ("aa:bb:cc:dd:ee:ff")
  std::string receiver_id;     // CsiPacket.receiver_id
  size_t max_open_groups = 64;
  int64_t max_group_span_ns = 50'000'000;  // 50 ms
};

// Everything counted on the way from UDP payloads to CsiPackets.
struct NexmonCounts {
  uint64_t frames = 0;  // payloads offered to Decode
  std::array<uint64_t, kNumNexmonFrameErrors> malformed{};  // by NexmonFrameError (index 0 unused)
  uint64_t unexpected_core = 0;    // core not in core_mask
  uint64_t unexpected_stream = 0;  // stream not in stream_mask
  uint64_t duplicate_frames = 0;   // a second frame for one core/stream of a packet
  uint64_t incomplete_packets = 0;    // groups given up before every frame arrived
  uint64_t inconsistent_packets = 0;  // frames of one group with another chanspec or chip
  uint64_t rejected_packets = 0;      // assembled, then refused by the input checks
  uint64_t packets = 0;               // CsiPackets emitted
  uint8_t cores_seen = 0;             // bit per core seen in decodable frames
  uint8_t streams_seen = 0;
  std::string first_rejection;        // the input check's reason for the first rejected packet

  uint64_t malformed_total() const;
  // One line: "frames 1200, packets 300, malformed 2 (bad_magic 1, too_short 1), ...";
  // zero counts other than frames and packets are left out.
  std::string Summary() const;
};

// Parses a makecsiparams-style mask ("0xf", "15", "0b101" is not accepted):
// 1..0xff. False if malformed or zero.
bool ParseNexmonMask(const std::string& text, uint8_t* mask);

class NexmonAssembler {
 public:
  explicit NexmonAssembler(NexmonAssemblyOptions options);

  // Decodes one UDP payload received at t_ns and adds it; complete packets
  // are appended to *out.
  void AddPayload(const uint8_t* data, size_t size, int64_t t_ns, NexmonChip chip,
                  std::vector<v1::CsiPacket>* out);
  // Adds an already decoded frame.
  void AddFrame(NexmonFrame frame, int64_t t_ns, std::vector<v1::CsiPacket>* out);
  // Gives up groups older than max_group_span_ns at now_ns (the live bridge
  // calls it when no frame comes).
  void Expire(int64_t now_ns);
  // Gives up every open group (end of input).
  void Flush();

  const NexmonCounts& counts() const { return counts_; }
  size_t open_groups() const { return open_.size(); }
  int num_rx() const { return num_rx_; }
  int num_tx() const { return num_tx_; }

 private:
  struct Group {
    std::array<uint8_t, 6> mac{};
    uint16_t sequence_control = 0;
    int64_t t_ns = 0;
    std::vector<NexmonFrame> slots;  // num_rx * num_tx, index m * num_tx + s
    std::vector<bool> filled;
    int missing = 0;
  };
  void Emit(const Group& g, std::vector<v1::CsiPacket>* out);

  NexmonAssemblyOptions options_;
  int num_rx_ = 0, num_tx_ = 0;
  std::array<int, 8> antenna_of_core_{};  // -1 = core not in the mask
  std::array<int, 8> stream_index_{};
  std::deque<Group> open_;  // oldest first
  NexmonCounts counts_;
};

}  // namespace viwid::tool
