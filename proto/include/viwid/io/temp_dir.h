// A fresh directory for scratch files, removed with everything in it when
// the object goes out of scope (the tool's bag conversion, tests).
#pragma once

#include <string>

namespace viwid::io {

class TempDir {
 public:
  // <base>/<prefix>XXXXXX, made by mkdtemp(3); `base` empty: $TMPDIR, else
  // /tmp. Throws std::runtime_error (with the reason) when it cannot be made.
  explicit TempDir(const std::string& prefix, const std::string& base = "");
  ~TempDir();  // best effort: never throws
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace viwid::io
