// The AP map file loader (the daemon's checkpoint at start, control load_map):
// DecodeMapFile, then the translation and checks of every AP (FromProto).
#include <cstddef>
#include <cstdint>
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
  viwid::v1::MapFile file;
  std::string error;
  if (!viwid::io::DecodeMapFile(std::string_view(reinterpret_cast<const char*>(data), size), &file,
                                &error)) {
    return 0;
  }
  std::vector<viwid::est::ApEstimate> aps;
  static const size_t max_aps = viwid::io::DefaultDaemonConfig().estimator().max_aps();
  viwid::daemon::FromProto(file.map(), max_aps, &aps, &error);
  return 0;
}
