// A stream of input messages through the daemon's path: each message is
// parsed, validated and (if valid) processed by one Pipeline, as viwidd does
// for one connection. The input is a sequence of frames [uint16 little-endian
// length][that many bytes]; a stream shows ordering, reordering, frontend
// windows and estimator solves that a single message cannot reach.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "quiet_glog.h"
#include "viwid/daemon/counters.h"
#include "viwid/daemon/pipeline.h"
#include "viwid/daemon/pipeline_options.h"
#include "viwid/io/config.h"
#include "viwid/io/validate.h"

namespace {

// Bounds the work per input (each odometry keyframe may run a solve).
constexpr int kMaxMessages = 200;

const viwid::daemon::PipelineOptions& Options() {
  static const viwid::daemon::PipelineOptions options = [] {
    viwid::daemon::PipelineOptions o;
    std::string error;
    if (!viwid::daemon::MakePipelineOptions(viwid::io::DefaultDaemonConfig(), &o, &error)) {
      __builtin_trap();
    }
    return o;
  }();
  return options;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  viwid::fuzz::SilenceLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const size_t max_bytes = viwid::io::DefaultDaemonConfig().limits().max_message_bytes();
  viwid::daemon::DaemonCounters counters;
  std::string error;
  auto pipeline = viwid::daemon::Pipeline::Create(Options(), &counters, &error);
  if (!pipeline) __builtin_trap();
  viwid::daemon::PipelineOutput out;
  size_t pos = 0;
  for (int i = 0; i < kMaxMessages && pos + 2 <= size; ++i) {
    const size_t len = std::min<size_t>(data[pos] | (data[pos + 1] << 8), size - pos - 2);
    pos += 2;
    viwid::v1::Envelope env;
    const bool parsed =
        viwid::io::ParseEnvelope(data + pos, len, max_bytes, &env) == viwid::io::Reason::kOk;
    pos += len;
    if (!parsed || !viwid::io::ValidateEnvelope(env).ok()) continue;
    out.Clear();
    pipeline->Process(std::move(env), &out);
  }
  out.Clear();
  pipeline->Flush(&out);
  // The pipeline catches exceptions of the cores as a last line of defence;
  // for input that passed the validators, one is a bug.
  if (counters.other.Get("pipeline/core_exception") != 0) __builtin_trap();
  pipeline->ApMap();
  return 0;
}
