// AP map files (control.proto's MapFile): the daemon's checkpoint and the
// files of save_map / load_map. Layout, all integers little-endian:
//   offset  0: 8 bytes  magic "VIWIDMAP"
//   offset  8: uint32   format version (1)
//   offset 12: uint32   CRC-32 (zlib) of the payload
//   offset 16: uint64   payload length in bytes
//   offset 24: payload  a serialized viwid.v1.MapFile
// A file is used whole or not at all: any damage is an error and the output
// is left untouched.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "viwid/v1/control.pb.h"

namespace viwid::io {

inline constexpr char kMapFileMagic[8] = {'V', 'I', 'W', 'I', 'D', 'M', 'A', 'P'};
inline constexpr uint32_t kMapFileVersion = 1;
inline constexpr size_t kMapFileHeaderBytes = 24;
// A map of thousands of APs is well under 1 MiB; refuse anything absurd.
inline constexpr uint64_t kMaxMapFileBytes = 64ull << 20;

// The bytes of a map file. Sets MapFile.format_version to 1 and, when they are
// empty/0, daemon_version to this build's version and saved_unix_ns to now.
std::string EncodeMapFile(const v1::MapFile& map);

// Checks magic, version, length, checksum and payload; on success replaces
// *out. On failure returns false with *error saying what is wrong.
bool DecodeMapFile(std::string_view bytes, v1::MapFile* out, std::string* error);

// Writes atomically: a temporary file in the same directory, fsync, rename
// over `path`, fsync of the directory. Either the old file or the complete
// new one is there afterwards, never a mix; no temporary file is left behind.
bool WriteMapFile(const std::string& path, const v1::MapFile& map, std::string* error);

// WriteMapFile's temporary files for `path` are named
// "<dir>/" + MapFileTemporaryPrefix(<base name of path>) + 6 random characters.
// A process killed between creating and renaming one leaves it behind; the
// daemon removes such leftovers at start (never reads them).
std::string MapFileTemporaryPrefix(const std::string& base_name);

// Reads and decodes `path`. Errors start with the path.
bool ReadMapFile(const std::string& path, v1::MapFile* out, std::string* error);

}  // namespace viwid::io
