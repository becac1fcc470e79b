// CurveZMQ key files, shared by viwidd, the C++ client library, `viwid keygen`
// and (in Python) clients/python/viwid/keys.py. Text only: no ZeroMQ here.
//
// Format (docs/daemon.md, "Security"): a key is the Z85 text zmq_curve_keypair
// produces, 40 characters encoding 32 bytes. A key file holds exactly one key
// on a line of its own; blank lines and lines starting with '#' are ignored.
// `viwid keygen --name NAME` writes NAME.key (the public key, mode 0644) and
// NAME.secret (the secret key, mode 0600).
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace viwid::io {

inline constexpr size_t kZ85KeyChars = 40;
inline constexpr const char* kPublicKeySuffix = ".key";
inline constexpr const char* kSecretKeySuffix = ".secret";

// True when `text` is 40 characters of the Z85 alphabet whose every
// 5-character group encodes a 32-bit value (so it decodes to 32 bytes).
bool IsZ85Key(std::string_view text);

// Z85 text of 32 bytes (a binary key, as a ZAP request carries it); "" when
// `bytes` is not 32 bytes long.
std::string Z85EncodeKey(std::string_view bytes);

enum class KeyFileKind { kPublic, kSecret };

// Reads one key file. Refused with *error naming the file: missing or
// unreadable, not a regular file, larger than 4 KiB, no key line or more than
// one, a line that is not a Z85 key; a secret file whose mode grants group or
// other any access (it must be 0600 or 0400), a public file writable by group
// or other.
bool ReadCurveKeyFile(const std::string& path, KeyFileKind kind, std::string* key,
                      std::string* error);

// The text `viwid keygen` writes: a comment naming the file's role, the key.
std::string CurveKeyFileText(KeyFileKind kind, const std::string& name, const std::string& key);

// Key pair names become file names: 1..64 of [A-Za-z0-9._-], not starting
// with '.'.
bool IsValidKeyName(const std::string& name);

// Writes DIR/NAME.key (0644) and DIR/NAME.secret (0600), creating DIR (0755)
// when missing. Without `force`, refuses when either file exists and writes
// neither. *written gets the two paths (public first).
bool WriteCurveKeyPair(const std::string& dir, const std::string& name,
                       const std::string& public_key, const std::string& secret_key, bool force,
                       std::vector<std::string>* written, std::string* error);

// The allowed clients: every regular "*.key" file directly in `dir` (hidden
// files skipped), read as public key files. Files that fail are listed in
// `problems` and allow nobody.
struct AllowedClientKeys {
  std::map<std::string, std::string> name_by_key;  // Z85 key -> file name without ".key"
  std::vector<std::string> problems;               // one message per refused file
};
// False (with *error) when `dir` cannot be read, is not a directory, is
// writable by group or other (anyone who can add a file there could let
// themselves in), or holds more than 10000 entries.
bool ReadAllowedClientKeys(const std::string& dir, AllowedClientKeys* keys, std::string* error);

}  // namespace viwid::io
