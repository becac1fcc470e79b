// Scratch directories (temp_dir.h).
#include "viwid/io/temp_dir.h"

#include <stdlib.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace viwid::io {

TempDir::TempDir(const std::string& prefix, const std::string& base) {
  const char* tmpdir = std::getenv("TMPDIR");
  const std::string dir = !base.empty() ? base : tmpdir && *tmpdir ? tmpdir : "/tmp";
  std::string templ = dir + "/" + prefix + "XXXXXX";
  if (::mkdtemp(templ.data()) == nullptr) {
    throw std::runtime_error("cannot create a temporary directory " + templ + ": " +
                             std::strerror(errno));
  }
  path_ = templ;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace viwid::io
