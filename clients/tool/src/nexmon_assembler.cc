#include "viwid/tool/nexmon_assembler.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "viwid/io/validate.h"
#include "viwid/tool/npz_csi.h"

namespace viwid::tool {
namespace {

// Bit i of mask set -> its rank among the set bits; -1 otherwise.
std::array<int, 8> RanksOf(uint8_t mask, int* count) {
  std::array<int, 8> rank{};
  int n = 0;
  for (int i = 0; i < 8; ++i) rank[static_cast<size_t>(i)] = (mask >> i) & 1 ? n++ : -1;
  *count = n;
  return rank;
}

}  // namespace

uint64_t NexmonCounts::malformed_total() const {
  uint64_t n = 0;
  for (uint64_t v : malformed) n += v;
  return n;
}

std::string NexmonCounts::Summary() const {
  std::string s = "frames " + std::to_string(frames) + ", packets " + std::to_string(packets);
  if (const uint64_t bad = malformed_total()) {
    s += ", malformed " + std::to_string(bad) + " (";
    bool first = true;
    for (size_t i = 1; i < malformed.size(); ++i) {
      if (malformed[i] == 0) continue;
      if (!first) s += ", ";
      first = false;
      s += std::string(ToString(static_cast<NexmonFrameError>(i))) + " " +
           std::to_string(malformed[i]);
    }
    s += ")";
  }
  auto add = [&s](const char* name, uint64_t v) {
    if (v) s += std::string(", ") + name + " " + std::to_string(v);
  };
  add("frames from other cores", unexpected_core);
  add("frames from other streams", unexpected_stream);
  add("duplicate frames", duplicate_frames);
  add("incomplete packets", incomplete_packets);
  add("inconsistent packets", inconsistent_packets);
  add("rejected packets", rejected_packets);
  if (unexpected_core || unexpected_stream) {
    char seen[64];
    std::snprintf(seen, sizeof(seen), " (seen: cores 0x%02x, streams 0x%02x)", cores_seen,
                  streams_seen);
    s += seen;
  }
  return s;
}

bool ParseNexmonMask(const std::string& text, uint8_t* mask) {
  if (text.empty() || text.size() > 8) return false;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 0);
  if (end == text.c_str() || *end != '\0' || v < 1 || v > 0xff) return false;
  *mask = static_cast<uint8_t>(v);
  return true;
}

NexmonAssembler::NexmonAssembler(NexmonAssemblyOptions options) : options_(std::move(options)) {
  antenna_of_core_ = RanksOf(options_.core_mask, &num_rx_);
  stream_index_ = RanksOf(options_.stream_mask, &num_tx_);
  if (options_.max_open_groups == 0) options_.max_open_groups = 1;
}

void NexmonAssembler::AddPayload(const uint8_t* data, size_t size, int64_t t_ns, NexmonChip chip,
                                 std::vector<v1::CsiPacket>* out) {
  ++counts_.frames;
  NexmonFrame f;
  const NexmonFrameError e = DecodeNexmonFrame(data, size, chip, &f);
  if (e != NexmonFrameError::kOk) {
    ++counts_.malformed[static_cast<size_t>(e)];
    return;
  }
  AddFrame(std::move(f), t_ns, out);
}

void NexmonAssembler::AddFrame(NexmonFrame f, int64_t t_ns, std::vector<v1::CsiPacket>* out) {
  Expire(t_ns);
  counts_.cores_seen |= static_cast<uint8_t>(1u << f.core);
  counts_.streams_seen |= static_cast<uint8_t>(1u << f.spatial_stream);
  const int m = antenna_of_core_[static_cast<size_t>(f.core)];
  const int s = stream_index_[static_cast<size_t>(f.spatial_stream)];
  if (m < 0) {
    ++counts_.unexpected_core;
    return;
  }
  if (s < 0) {
    ++counts_.unexpected_stream;
    return;
  }
  auto it = std::find_if(open_.begin(), open_.end(), [&f](const Group& g) {
    return g.sequence_control == f.sequence_control && g.mac == f.mac;
  });
  if (it == open_.end()) {
    if (open_.size() >= options_.max_open_groups) {
      open_.pop_front();
      ++counts_.incomplete_packets;
    }
    Group g;
    g.mac = f.mac;
    g.sequence_control = f.sequence_control;
    g.t_ns = t_ns;
    g.slots.resize(static_cast<size_t>(num_rx_ * num_tx_));
    g.filled.assign(g.slots.size(), false);
    g.missing = num_rx_ * num_tx_;
    open_.push_back(std::move(g));
    it = open_.end() - 1;
  } else {
    // Index 0's frame is not necessarily filled; any filled slot will do.
    const auto first = std::find(it->filled.begin(), it->filled.end(), true);
    const NexmonFrame& ref = it->slots[static_cast<size_t>(first - it->filled.begin())];
    if (ref.chanspec != f.chanspec || ref.chip != f.chip) {
      open_.erase(it);
      ++counts_.inconsistent_packets;
      return;
    }
  }
  const size_t slot = static_cast<size_t>(m * num_tx_ + s);
  if (it->filled[slot]) {
    ++counts_.duplicate_frames;
    return;
  }
  it->slots[slot] = std::move(f);
  it->filled[slot] = true;
  if (--it->missing > 0) return;
  const Group done = std::move(*it);
  open_.erase(it);
  Emit(done, out);
}

void NexmonAssembler::Expire(int64_t now_ns) {
  const size_t before = open_.size();
  open_.erase(std::remove_if(open_.begin(), open_.end(),
                             [&](const Group& g) {
                               return now_ns - g.t_ns > options_.max_group_span_ns;
                             }),
              open_.end());
  counts_.incomplete_packets += before - open_.size();
}

void NexmonAssembler::Flush() {
  counts_.incomplete_packets += open_.size();
  open_.clear();
}

void NexmonAssembler::Emit(const Group& g, std::vector<v1::CsiPacket>* out) {
  const NexmonFrame& f0 = g.slots[0];
  const std::vector<int>& tones = NexmonUsableTones(f0.bandwidth_mhz);
  v1::CsiPacket p;
  p.set_timestamp_ns(g.t_ns);
  p.set_transmitter_mac(options_.ap_id.empty() ? f0.MacString() : options_.ap_id);
  p.set_receiver_id(options_.receiver_id);
  p.set_channel(static_cast<uint32_t>(f0.channel));
  p.set_bandwidth(BandwidthOfMhz(f0.bandwidth_mhz));
  p.set_num_rx(static_cast<uint32_t>(num_rx_));
  p.set_num_tx(static_cast<uint32_t>(num_tx_));
  p.set_subcarrier_table(v1::SUBCARRIER_TABLE_CUSTOM);
  p.mutable_subcarrier_indices()->Reserve(static_cast<int>(tones.size()));
  for (int k : tones) p.add_subcarrier_indices(k);
  p.mutable_csi()->Reserve(static_cast<int>(2 * tones.size() * g.slots.size()));
  // Wire order: subcarrier-major, then rx, then tx; the frames are per rx/tx.
  for (int k : tones) {
    for (const NexmonFrame& f : g.slots) {
      const std::complex<float> v = f.bins[f.BinOf(k)];
      p.add_csi(v.real());
      p.add_csi(v.imag());
    }
  }
  // The extractor writes the RSSI of the received packet into every frame.
  p.set_rssi_dbm(f0.rssi_dbm);
  p.set_sequence(g.sequence_control >> 4);
  const io::Validation v = io::ValidateCsiPacket(p);
  if (!v.ok()) {
    if (counts_.rejected_packets == 0) {
      counts_.first_rejection = std::string(io::ToString(v.reason)) + " in " + v.field;
    }
    ++counts_.rejected_packets;
    return;
  }
  ++counts_.packets;
  out->push_back(std::move(p));
}

}  // namespace viwid::tool
