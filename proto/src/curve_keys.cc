#include "viwid/io/curve_keys.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

namespace viwid::io {
namespace {

constexpr char kZ85Alphabet[] =
    "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#";
constexpr size_t kMaxKeyFileBytes = 4096;
constexpr size_t kMaxDirEntries = 10000;

const char* KindName(KeyFileKind kind) {
  return kind == KeyFileKind::kSecret ? "secret key" : "public key";
}

std::string ModeText(mode_t mode) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "%04o", static_cast<unsigned>(mode & 07777));
  return buf;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string Trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return "";
  const auto last = s.find_last_not_of(" \t\r");
  return std::string(s.substr(first, last - first + 1));
}

// The one key line of a key file's text.
bool ParseKeyText(const std::string& text, std::string* key, std::string* why) {
  std::vector<std::string> keys;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = Trim(std::string_view(text).substr(start, end - start));
    if (!line.empty() && line[0] != '#') keys.push_back(line);
    start = end + 1;
  }
  if (keys.size() != 1) {
    *why = keys.empty() ? "holds no key" : "holds more than one key line";
    return false;
  }
  if (!IsZ85Key(keys[0])) {
    *why = "is not a CurveZMQ key (expected 40 characters of Z85, as `viwid keygen` writes)";
    return false;
  }
  *key = keys[0];
  return true;
}

bool WriteFileAtomically(const std::string& path, const std::string& text, mode_t mode, bool force,
                         std::string* error) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) {
    *error = "cannot create '" + tmp + "': " + std::strerror(errno);
    return false;
  }
  // fchmod: the umask must not widen or narrow what the key file needs.
  bool ok = ::fchmod(fd, mode) == 0 &&
            ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
            ::fsync(fd) == 0;
  const int write_errno = errno;
  ok = (::close(fd) == 0) && ok;
  if (!ok) {
    ::unlink(tmp.c_str());
    *error = "cannot write '" + tmp + "': " + std::strerror(write_errno);
    return false;
  }
  // Without force, link() refuses an existing target atomically.
  const int rc = force ? ::rename(tmp.c_str(), path.c_str()) : ::link(tmp.c_str(), path.c_str());
  const int place_errno = errno;
  if (!force || rc != 0) ::unlink(tmp.c_str());
  if (rc != 0) {
    *error = "cannot write '" + path + "': " + std::strerror(place_errno);
    return false;
  }
  return true;
}

}  // namespace

bool IsZ85Key(std::string_view text) {
  if (text.size() != kZ85KeyChars) return false;
  for (size_t group = 0; group < kZ85KeyChars; group += 5) {
    uint64_t value = 0;
    for (size_t i = group; i < group + 5; ++i) {
      const char* p = text[i] == '\0' ? nullptr : std::strchr(kZ85Alphabet, text[i]);
      if (p == nullptr) return false;
      value = value * 85 + static_cast<uint64_t>(p - kZ85Alphabet);
    }
    if (value > 0xffffffffull) return false;
  }
  return true;
}

std::string Z85EncodeKey(std::string_view bytes) {
  if (bytes.size() != 32) return "";
  std::string out;
  out.reserve(kZ85KeyChars);
  for (size_t i = 0; i < bytes.size(); i += 4) {
    uint32_t value = 0;
    for (size_t j = i; j < i + 4; ++j) value = value * 256 + static_cast<unsigned char>(bytes[j]);
    char group[5];
    for (int k = 4; k >= 0; --k) {
      group[k] = kZ85Alphabet[value % 85];
      value /= 85;
    }
    out.append(group, 5);
  }
  return out;
}

bool ReadCurveKeyFile(const std::string& path, KeyFileKind kind, std::string* key,
                      std::string* error) {
  const std::string what = std::string("CurveZMQ ") + KindName(kind) + " file '" + path + "'";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    *error = what + ": " + std::strerror(errno);
    return false;
  }
  std::unique_ptr<int, void (*)(int*)> closer(new int(fd), [](int* f) {
    ::close(*f);
    delete f;
  });
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    *error = what + ": not a regular file";
    return false;
  }
  if (kind == KeyFileKind::kSecret && (st.st_mode & 077) != 0) {
    *error = what + " is accessible by group or other (mode " + ModeText(st.st_mode) +
             "); it must be readable by its owner only: chmod 600 '" + path + "'";
    return false;
  }
  if (kind == KeyFileKind::kPublic && (st.st_mode & 022) != 0) {
    *error = what + " is writable by group or other (mode " + ModeText(st.st_mode) + ")";
    return false;
  }
  if (static_cast<size_t>(st.st_size) > kMaxKeyFileBytes) {
    *error = what + ": larger than " + std::to_string(kMaxKeyFileBytes) + " bytes";
    return false;
  }
  std::string text(kMaxKeyFileBytes + 1, '\0');
  size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(fd, &text[got], text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      *error = what + ": " + std::strerror(errno);
      return false;
    }
    if (n == 0) break;
    got += static_cast<size_t>(n);
  }
  if (got > kMaxKeyFileBytes) {
    *error = what + ": larger than " + std::to_string(kMaxKeyFileBytes) + " bytes";
    return false;
  }
  text.resize(got);
  std::string why;
  if (!ParseKeyText(text, key, &why)) {
    *error = what + " " + why;
    return false;
  }
  return true;
}

std::string CurveKeyFileText(KeyFileKind kind, const std::string& name, const std::string& key) {
  std::string text = "# viwid CurveZMQ " + std::string(KindName(kind)) + " '" + name +
                     "' (Z85, written by viwid keygen)\n";
  if (kind == KeyFileKind::kSecret) {
    text += "# Keep secret: readable by its owner only (mode 0600).\n";
  } else {
    text +=
        "# A daemon's key: give it to its clients (--server-key). A client's key: put it\n"
        "# into the daemon's curve_allowed_clients_dir to let that client in.\n";
  }
  return text + key + "\n";
}

bool IsValidKeyName(const std::string& name) {
  if (name.empty() || name.size() > 64 || name[0] == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

bool WriteCurveKeyPair(const std::string& dir, const std::string& name,
                       const std::string& public_key, const std::string& secret_key, bool force,
                       std::vector<std::string>* written, std::string* error) {
  if (!IsValidKeyName(name)) {
    *error = "key name '" + name + "': use 1..64 of A-Z a-z 0-9 . _ - (not starting with '.')";
    return false;
  }
  if (!IsZ85Key(public_key) || !IsZ85Key(secret_key)) {
    *error = "internal error: the generated keys are not Z85";
    return false;
  }
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    *error = "cannot create directory '" + dir + "': " + std::strerror(errno);
    return false;
  }
  const std::string pub = dir + "/" + name + kPublicKeySuffix;
  const std::string sec = dir + "/" + name + kSecretKeySuffix;
  if (!force) {
    for (const std::string& p : {pub, sec}) {
      struct stat st {};
      if (::lstat(p.c_str(), &st) == 0) {
        *error = "'" + p + "' exists; not overwriting it (--force replaces the key pair)";
        return false;
      }
    }
  }
  // The secret first: a public key without its secret is useless, the
  // reverse can be recovered from (clients derive the public key).
  if (!WriteFileAtomically(sec, CurveKeyFileText(KeyFileKind::kSecret, name, secret_key), 0600,
                           force, error) ||
      !WriteFileAtomically(pub, CurveKeyFileText(KeyFileKind::kPublic, name, public_key), 0644,
                           force, error)) {
    return false;
  }
  *written = {pub, sec};
  return true;
}

bool ReadAllowedClientKeys(const std::string& dir, AllowedClientKeys* keys, std::string* error) {
  keys->name_by_key.clear();
  keys->problems.clear();
  const std::string what = "CurveZMQ allowed clients directory '" + dir + "'";
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) {
    *error = what + ": " + std::strerror(errno);
    return false;
  }
  if (!S_ISDIR(st.st_mode)) {
    *error = what + ": not a directory";
    return false;
  }
  if ((st.st_mode & 022) != 0) {
    *error = what + " is writable by group or other (mode " + ModeText(st.st_mode) +
             "): anyone who may add a file there could let themselves in";
    return false;
  }
  std::unique_ptr<DIR, int (*)(DIR*)> d(::opendir(dir.c_str()), ::closedir);
  if (!d) {
    *error = what + ": " + std::strerror(errno);
    return false;
  }
  std::vector<std::string> names;
  size_t entries = 0;
  while (const dirent* e = ::readdir(d.get())) {
    if (++entries > kMaxDirEntries) {
      *error = what + " holds more than " + std::to_string(kMaxDirEntries) + " entries";
      return false;
    }
    const std::string n = e->d_name;
    if (n[0] == '.' || !EndsWith(n, kPublicKeySuffix) ||
        n.size() == std::strlen(kPublicKeySuffix)) {
      continue;
    }
    names.push_back(n);
  }
  std::sort(names.begin(), names.end());  // a key in two files is named by the first
  for (const std::string& n : names) {
    std::string key, why;
    if (!ReadCurveKeyFile(dir + "/" + n, KeyFileKind::kPublic, &key, &why)) {
      keys->problems.push_back(why);
      continue;
    }
    keys->name_by_key.emplace(key, n.substr(0, n.size() - std::strlen(kPublicKeySuffix)));
  }
  return true;
}

}  // namespace viwid::io
