// AP map files: fixed 24-byte header, checksummed payload, atomic replace.
#include "viwid/io/map_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "crc32.h"
#include "viwid/io/validate.h"
#include "viwid/io/version.h"

namespace viwid::io {
namespace {

void PutLe(uint64_t v, int bytes, std::string* out) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

uint64_t GetLe(std::string_view in, size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) {
    v |= static_cast<uint64_t>(static_cast<unsigned char>(in[at + i])) << (8 * i);
  }
  return v;
}

std::string Errno(const std::string& what) { return what + ": " + std::strerror(errno); }

// A checksummed file can still carry values a buggy writer produced; the map
// seeds the estimator, so check what it would choke on.
bool CheckMap(const v1::ApMap& map, std::string* error) {
  for (int i = 0; i < map.aps_size(); ++i) {
    const v1::ApEstimate& ap = map.aps(i);
    const std::string where = "AP " + std::to_string(i);
    if (!IsValidIdentifier(ap.ap_mac(), 64)) {
      *error = where + " has an invalid identifier";
      return false;
    }
    const v1::Vector3& p = ap.position();
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
      *error = where + " (" + ap.ap_mac() + ") has a non-finite position";
      return false;
    }
    if (ap.covariance_size() != 0 && ap.covariance_size() != 9) {
      *error = where + " (" + ap.ap_mac() + ") has a covariance of " +
               std::to_string(ap.covariance_size()) + " values (expected 0 or 9)";
      return false;
    }
    for (double c : ap.covariance()) {
      if (!std::isfinite(c)) {
        *error = where + " (" + ap.ap_mac() + ") has a non-finite covariance";
        return false;
      }
    }
  }
  return true;
}

bool WriteAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return true;
}

// Splits "/a/b/c.map" into "/a/b" and "c.map"; "c.map" into "." and "c.map".
void SplitPath(const std::string& path, std::string* dir, std::string* base) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) {
    *dir = ".";
    *base = path;
  } else {
    *dir = slash == 0 ? "/" : path.substr(0, slash);
    *base = path.substr(slash + 1);
  }
}

}  // namespace

std::string EncodeMapFile(const v1::MapFile& map) {
  v1::MapFile m = map;
  m.set_format_version(kMapFileVersion);
  if (m.daemon_version().empty()) m.set_daemon_version(Version());
  if (m.saved_unix_ns() == 0) {
    m.set_saved_unix_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count());
  }
  const std::string payload = m.SerializeAsString();
  std::string out(kMapFileMagic, sizeof(kMapFileMagic));
  PutLe(kMapFileVersion, 4, &out);
  PutLe(Crc32(payload), 4, &out);
  PutLe(payload.size(), 8, &out);
  out += payload;
  return out;
}

bool DecodeMapFile(std::string_view bytes, v1::MapFile* out, std::string* error) {
  if (bytes.size() < kMapFileHeaderBytes) {
    *error = "too short for a map file (" + std::to_string(bytes.size()) + " bytes)";
    return false;
  }
  if (bytes.substr(0, sizeof(kMapFileMagic)) !=
      std::string_view(kMapFileMagic, sizeof(kMapFileMagic))) {
    *error = "not a viwid map file (wrong magic)";
    return false;
  }
  const uint64_t version = GetLe(bytes, 8, 4);
  if (version != kMapFileVersion) {
    *error = "map file format version " + std::to_string(version) +
             " is not supported (this build reads version " + std::to_string(kMapFileVersion) + ")";
    return false;
  }
  const uint64_t crc = GetLe(bytes, 12, 4);
  const uint64_t length = GetLe(bytes, 16, 8);
  const std::string_view payload = bytes.substr(kMapFileHeaderBytes);
  if (length != payload.size()) {
    *error = "payload length " + std::to_string(length) + " does not match the " +
             std::to_string(payload.size()) + " bytes after the header (truncated or appended to)";
    return false;
  }
  if (Crc32(payload) != crc) {
    *error = "checksum mismatch: the map file is corrupt";
    return false;
  }
  v1::MapFile parsed;
  if (payload.size() > static_cast<size_t>(INT32_MAX) ||
      !parsed.ParseFromArray(payload.data(), static_cast<int>(payload.size()))) {
    *error = "the map payload does not parse";
    return false;
  }
  if (parsed.format_version() != kMapFileVersion) {
    *error =
        "MapFile.format_version " + std::to_string(parsed.format_version()) + " is not supported";
    return false;
  }
  if (!CheckMap(parsed.map(), error)) return false;
  *out = std::move(parsed);
  return true;
}

std::string MapFileTemporaryPrefix(const std::string& base_name) {
  return "." + base_name + ".tmp-";
}

bool WriteMapFile(const std::string& path, const v1::MapFile& map, std::string* error) {
  const std::string bytes = EncodeMapFile(map);
  std::string dir, base;
  SplitPath(path, &dir, &base);
  if (base.empty()) {
    *error = path + ": not a file name";
    return false;
  }
  // The temporary file lives beside the target: rename() is atomic only
  // within one file system. The dot keeps it out of globs of *.map.
  std::string tmp = dir + "/" + MapFileTemporaryPrefix(base) + "XXXXXX";
  std::vector<char> name(tmp.begin(), tmp.end());
  name.push_back('\0');
  const int fd = mkostemp(name.data(), O_CLOEXEC);
  if (fd < 0) {
    *error = Errno("cannot create a temporary file in " + dir);
    return false;
  }
  tmp = name.data();
  bool ok = true;
  if (!WriteAll(fd, bytes)) {
    *error = Errno("write to " + tmp + " failed");
    ok = false;
  } else if (::fchmod(fd, 0644) != 0) {
    *error = Errno("chmod of " + tmp + " failed");
    ok = false;
  } else if (::fsync(fd) != 0) {
    *error = Errno("fsync of " + tmp + " failed");
    ok = false;
  }
  if (::close(fd) != 0 && ok) {
    *error = Errno("close of " + tmp + " failed");
    ok = false;
  }
  if (ok && ::rename(tmp.c_str(), path.c_str()) != 0) {
    *error = Errno("rename of " + tmp + " to " + path + " failed");
    ok = false;
  }
  if (!ok) {
    ::unlink(tmp.c_str());
    return false;
  }
  // Make the rename itself durable.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) {
    *error = Errno("cannot open directory " + dir + " to sync it");
    return false;
  }
  const bool synced = ::fsync(dfd) == 0;
  if (!synced) *error = Errno("fsync of directory " + dir + " failed");
  ::close(dfd);
  return synced;
}

bool ReadMapFile(const std::string& path, v1::MapFile* out, std::string* error) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    *error = Errno("cannot open map file " + path);
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    *error = Errno("cannot stat map file " + path);
    ::close(fd);
    return false;
  }
  if (!S_ISREG(st.st_mode) || static_cast<uint64_t>(st.st_size) > kMaxMapFileBytes) {
    *error =
        path + ": not a regular file of at most " + std::to_string(kMaxMapFileBytes) + " bytes";
    ::close(fd);
    return false;
  }
  std::string bytes(static_cast<size_t>(st.st_size), '\0');
  size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, &bytes[got], bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      *error = Errno("read of map file " + path + " failed");
      ::close(fd);
      return false;
    }
    if (n == 0) break;  // shrank while reading: the length check below reports it
    got += static_cast<size_t>(n);
  }
  ::close(fd);
  bytes.resize(got);
  std::string why;
  if (!DecodeMapFile(bytes, out, &why)) {
    *error = path + ": " + why;
    return false;
  }
  return true;
}

}  // namespace viwid::io
