// The daemon's input path for one ZeroMQ message, as ingest_loop.cc and the
// pipeline run it: ParseEnvelope (size limit), ValidateEnvelope, the
// translation into core types (translate.h) and, for a valid message, a fresh
// Pipeline (ordering, reordering buffer, CSI frontend, estimator) that
// processes it and flushes.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "quiet_glog.h"
#include "viwid/daemon/counters.h"
#include "viwid/daemon/pipeline.h"
#include "viwid/daemon/pipeline_options.h"
#include "viwid/daemon/translate.h"
#include "viwid/io/config.h"
#include "viwid/io/validate.h"

namespace {

// The daemon's default configuration; built once (the config parser has its
// own target).
const viwid::daemon::PipelineOptions& Options() {
  static const viwid::daemon::PipelineOptions options = [] {
    viwid::daemon::PipelineOptions o;
    std::string error;
    if (!viwid::daemon::MakePipelineOptions(viwid::io::DefaultDaemonConfig(), &o, &error)) {
      __builtin_trap();  // the default config must always work
    }
    return o;
  }();
  return options;
}

void Translate(const viwid::v1::Envelope& env) {
  using namespace viwid::daemon;
  if (env.has_odometry()) {
    ToOdometrySample(env.odometry());
  } else if (env.has_bearing()) {
    ToBearingMeasurement(env.bearing());
  } else if (env.has_csi()) {
    viwid::csi::CsiPacket packet;
    std::string error;
    ToCsiPacket(env.csi(), &packet, &error);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  viwid::fuzz::SilenceLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const size_t max_bytes = viwid::io::DefaultDaemonConfig().limits().max_message_bytes();
  viwid::v1::Envelope env;
  if (viwid::io::ParseEnvelope(data, size, max_bytes, &env) != viwid::io::Reason::kOk) return 0;
  env.DiscardUnknownFields();
  const viwid::io::Validation v = viwid::io::ValidateEnvelope(env);
  viwid::io::PayloadKind(env);
  viwid::io::ToString(v.reason);
  if (!v.ok()) return 0;
  Translate(env);

  viwid::daemon::DaemonCounters counters;
  std::string error;
  auto pipeline = viwid::daemon::Pipeline::Create(Options(), &counters, &error);
  if (!pipeline) __builtin_trap();
  viwid::daemon::PipelineOutput out;
  pipeline->Process(std::move(env), &out);
  pipeline->Flush(&out);
  // The pipeline catches exceptions of the cores as a last line of defence;
  // for input that passed the validators, one is a bug.
  if (counters.other.Get("pipeline/core_exception") != 0) __builtin_trap();
  return 0;
}
