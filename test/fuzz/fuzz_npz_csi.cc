// `viwid import --csi FILE.npz`: the WiROS-style CSI importer (ReadNpzCsi:
// libzip, every .npy member, shapes, metadata, the input validators). The
// members come from the fuzz input (npz_frames.h) and are written as a real
// .npz file, because ReadNpzCsi reads a path.
#include <unistd.h>
#include <zip.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "npz_frames.h"
#include "quiet_logs.h"
#include "viwid/tool/errors.h"
#include "viwid/tool/npz_csi.h"

namespace {

const std::string& TempPath() {
  static const std::string path = [] {
    // tmpfs when there is one: a file is written per input.
    const char* dir = std::getenv("TMPDIR");
    std::string where = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : (dir && dir[0] ? dir : "/tmp");
    return where + "/viwid_fuzz_npz_" + std::to_string(getpid()) + ".npz";
  }();
  return path;
}

bool WriteNpz(const std::string& path, const std::map<std::string, std::string>& members) {
  int err = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  if (!z) return false;
  for (const auto& [key, bytes] : members) {
    zip_source_t* s = zip_source_buffer(z, bytes.data(), bytes.size(), 0);
    if (!s || zip_file_add(z, (key + ".npy").c_str(), s, ZIP_FL_OVERWRITE) < 0) {
      zip_source_free(s);
      zip_discard(z);
      return false;
    }
    zip_set_file_compression(z, zip_get_num_entries(z, 0) - 1, ZIP_CM_STORE, 0);
  }
  return zip_close(z) == 0;  // reads the buffers; `members` outlives this
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  viwid::fuzz::SilenceProtobufLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::map<std::string, std::string> members = viwid::fuzz::SplitNpzFrames(data, size);
  const std::string& path = TempPath();
  if (members.empty() || !WriteNpz(path, members)) return 0;
  try {
    viwid::tool::NpzCsiReport report;
    viwid::tool::ReadNpzCsi(path, viwid::tool::NpzCsiOptions{}, &report);
  } catch (const viwid::tool::InputError&) {
  }
  unlink(path.c_str());
  return 0;
}
