// The recording reader (viwid replay / viwid run / viwid import's output) on
// arbitrary file contents, each envelope validated as replay does.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "quiet_logs.h"
#include "viwid/io/recording.h"
#include "viwid/io/validate.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  viwid::fuzz::SilenceProtobufLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  // Small limits so that "declared length beyond the limit" paths are reachable.
  viwid::io::RecordingLimits limits;
  limits.max_header_bytes = 4096;
  limits.max_record_bytes = 1 << 16;
  viwid::io::RecordingReader reader(limits);
  if (!reader.Open(&in)) return 0;
  viwid::v1::Envelope env;
  while (reader.Next(&env)) viwid::io::ValidateEnvelope(env);
  // A second call after the end/damage must return false with the same error.
  if (reader.Next(&env)) __builtin_trap();
  return 0;
}
