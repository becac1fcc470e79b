// The .npy parser (members of `viwid import --csi FILE.npz`), and reading
// every element of an array it accepts the way the CSI importer does.
#include <cstddef>
#include <cstdint>
#include <string>

#include "quiet_logs.h"
#include "viwid/tool/errors.h"
#include "viwid/tool/npy.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  viwid::fuzz::SilenceProtobufLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  viwid::tool::NpyArray a;
  try {
    a = viwid::tool::ParseNpy(std::string(reinterpret_cast<const char*>(data), size), "fuzz.npy");
  } catch (const viwid::tool::InputError&) {
    return 0;
  }
  const size_t n = a.size();
  if (n * a.item_size != a.data.size()) __builtin_trap();  // the parser's promise
  for (size_t i = 0; i < n; ++i) {
    if (a.is_numeric()) {
      a.AsDouble(i);
      a.AsComplex(i);
    } else {
      a.AsString(i);
    }
  }
  return 0;
}
