// zlib's CRC-32, the checksum of recordings and map files.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <string_view>

namespace viwid::io {

// crc32() takes a uInt length; callers pass at most 64 MiB (the record and
// map-file limits), far below 4 GiB.
inline uint32_t Crc32(std::string_view bytes) {
  return static_cast<uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

}  // namespace viwid::io
