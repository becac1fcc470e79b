// The configuration text parser and range checks (viwidd --config), and for a
// config that passes them, the daemon's translation into pipeline options.
#include <cstddef>
#include <cstdint>
#include <string>

#include "quiet_glog.h"
#include "viwid/daemon/pipeline_options.h"
#include "viwid/io/config.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  viwid::fuzz::SilenceLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > viwid::io::kMaxConfigBytes) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  viwid::v1::DaemonConfig config;
  std::string error;
  if (!viwid::io::ParseDaemonConfig(text, "fuzz.textproto", &config, &error)) return 0;
  if (!viwid::io::CheckDaemonConfig(config, &error)) return 0;
  viwid::io::ConfigToText(config);
  viwid::daemon::PipelineOptions options;
  // The calibration file named by the config is not read here (a path, not bytes).
  config.mutable_frontend()->clear_calibration_file();
  viwid::daemon::MakePipelineOptions(config, &options, &error);
  return 0;
}
