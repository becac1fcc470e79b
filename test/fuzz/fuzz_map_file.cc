// The AP map file loader (the daemon's checkpoint at start, control load_map):
// DecodeMapFile, then the translation and checks of every AP (FromProto).
// An input that does not start with the magic is taken as the payload and
// given a valid header (length and CRC-32), so that mutations reach the
// MapFile parsing and FromProto instead of dying at the checksum.
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "quiet_glog.h"
#include "viwid/daemon/translate.h"
#include "viwid/io/config.h"
#include "viwid/io/map_file.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  viwid::fuzz::SilenceLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (bytes.compare(0, sizeof(viwid::io::kMapFileMagic), viwid::io::kMapFileMagic,
                    sizeof(viwid::io::kMapFileMagic)) != 0) {
    std::string header(viwid::io::kMapFileHeaderBytes, '\0');
    const uint32_t version = viwid::io::kMapFileVersion;
    const uint32_t crc = static_cast<uint32_t>(
        crc32(0, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
    const uint64_t length = bytes.size();
    std::memcpy(&header[0], viwid::io::kMapFileMagic, 8);  // little-endian host (x86, arm)
    std::memcpy(&header[8], &version, 4);
    std::memcpy(&header[12], &crc, 4);
    std::memcpy(&header[16], &length, 8);
    bytes = header + bytes;
  }
  viwid::v1::MapFile file;
  std::string error;
  if (!viwid::io::DecodeMapFile(bytes, &file, &error)) {
    return 0;
  }
  std::vector<viwid::est::ApEstimate> aps;
  static const size_t max_aps = viwid::io::DefaultDaemonConfig().estimator().max_aps();
  viwid::daemon::FromProto(file.map(), max_aps, &aps, &error);
  return 0;
}
