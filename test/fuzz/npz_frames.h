// The fuzz input format of the .npz CSI importer, shared by the fuzzer and
// the seed generator: a sequence of members, each
//   [uint8 key index][uint16 little-endian length][that many .npy bytes]
// with the key index into kNpzKeys (mod its size). Fuzzing the members
// instead of the zip bytes keeps the mutations inside the .npy data, where
// the importer's own logic is: a mutated zip mostly fails libzip's CRC check.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

namespace viwid::fuzz {

inline constexpr const char* kNpzKeys[] = {"H", "rssi", "t", "mac", "chan", "bw", "channel"};
inline constexpr size_t kNumNpzKeys = sizeof(kNpzKeys) / sizeof(kNpzKeys[0]);

inline std::map<std::string, std::string> SplitNpzFrames(const uint8_t* data, size_t size) {
  std::map<std::string, std::string> members;
  size_t pos = 0;
  while (pos + 3 <= size) {
    const char* key = kNpzKeys[data[pos] % kNumNpzKeys];
    const size_t len = std::min<size_t>(data[pos + 1] | (data[pos + 2] << 8), size - pos - 3);
    members[key] = std::string(reinterpret_cast<const char*>(data + pos + 3), len);
    pos += 3 + len;
  }
  return members;
}

inline std::string JoinNpzFrames(const std::map<std::string, std::string>& members) {
  std::string out;
  for (const auto& [key, bytes] : members) {
    size_t index = 0;
    while (index < kNumNpzKeys && key != kNpzKeys[index]) ++index;
    out += static_cast<char>(index);
    out += static_cast<char>(bytes.size() & 0xff);
    out += static_cast<char>((bytes.size() >> 8) & 0xff);
    out += bytes;
  }
  return out;
}

}  // namespace viwid::fuzz
