// viwid replay R [--speed X | --fast] [--endpoint URL | --config FILE]
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include "viwid/client/control.h"
#include "viwid/client/publisher.h"
#include "viwid/io/recording.h"
#include "viwid/io/validate.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/convert.h"
#include "viwid/tool/daemon_options.h"
#include "viwid/tool/flow_control.h"
#include "viwid/tool/progress.h"

namespace viwid::tool {
namespace {

uint64_t FileSize(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<uint64_t>(st.st_size) : 0;
}

bool IsInput(const v1::Envelope& e) { return e.has_csi() || e.has_bearing() || e.has_odometry(); }

}  // namespace

int CmdReplay(int argc, char** argv) {
  ArgParser p("replay", "R [--speed X | --fast] [--endpoint URL | --config FILE]",
              "Sends the sensor messages of recording R (odometry, CSI, bearings; outputs\n"
              "such as poses are skipped) to a daemon's input socket: in real time by\n"
              "default, --speed X times faster, or --fast: as fast as the daemon takes them\n"
              "without loss — the replay reads the daemon's counters over the control socket\n"
              "and keeps at most --window messages in flight, because a daemon drops input\n"
              "(counted) when its queue is full. Messages the input checks would refuse are\n"
              "skipped and counted here. A progress bar with rate and ETA is drawn when\n"
              "stdout is a terminal.");
  p.AddPositional("R", "the recording");
  p.AddOption("speed", "X", "replay X times real time (0.001..1e6)");
  p.AddFlag("fast", "as fast as the daemon takes it, without loss");
  AddDaemonOptions(p, "the daemon's input endpoint (default: the daemon's default)");
  p.AddOption("control-endpoint", "URL", "the daemon's control endpoint (for --fast)");
  p.AddOption("window", "N", "--fast: most messages in flight", "300");
  p.AddOption("stall-timeout-ms", "MS", "--fast: give up when the daemon takes nothing this long",
              "20000");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  const bool fast = p.GetFlag("fast");
  if (fast && p.Has("speed")) throw UsageError("--speed and --fast exclude each other");
  const double speed = p.Has("speed") ? p.GetDouble("speed") : 1.0;
  // Bounded: the wall-clock offset (t - t0) / speed is int64 ns, which holds
  // ~100 days of recording at the slowest speed.
  if (!(speed >= 1e-3 && speed <= 1e6)) throw UsageError("--speed must be in 0.001..1e6");
  const int64_t window = p.GetInt("window");
  if (window < 1 || window > 100000) throw UsageError("--window must be in 1..100000");
  const std::chrono::milliseconds stall_timeout(p.GetInt("stall-timeout-ms", 1, 3600000));

  const std::string path = p.Get("R");
  io::RecordingReader reader;
  if (!reader.Open(path)) throw std::runtime_error(reader.error().message);
  const client::Endpoints eps = DaemonEndpoints(p);
  client::PublisherOptions po;
  po.socket = DaemonSocketOptions(p);
  client::Publisher pub(EndpointOr(p, eps.input), po);
  client::ControlOptions co;
  co.socket = DaemonSocketOptions(p);
  co.timeout_ms = TimeoutMs(p);
  client::ControlClient control(p.Has("control-endpoint") ? p.Get("control-endpoint") : eps.control,
                                co);
  FlowControl flow(&control, static_cast<uint64_t>(window), stall_timeout);
  if (fast) flow.Start();  // also checks that a daemon is there

  ProgressBar bar(stdout, FileSize(path), "msg");
  const auto wall0 = std::chrono::steady_clock::now();
  int64_t t0 = 0;
  uint64_t sent = 0, skipped_output = 0, skipped_invalid = 0;
  v1::Envelope e;
  while (reader.Next(&e)) {
    if (!IsInput(e)) {
      ++skipped_output;
      continue;
    }
    if (!io::ValidateEnvelope(e).ok()) {
      ++skipped_invalid;
      continue;
    }
    const int64_t t = EnvelopeTime(e);
    if (fast) {
      flow.WaitForCredit(sent);
    } else {
      if (t0 == 0) t0 = t;
      const auto due = wall0 + std::chrono::nanoseconds(
                                   static_cast<int64_t>(static_cast<double>(t - t0) / speed));
      std::this_thread::sleep_until(due);
    }
    // A daemon that is gone leaves the socket's queue full; don't hang.
    if (!pub.Send(e, 10000)) {
      throw std::runtime_error("the daemon has taken no message for 10 s (is it running?)");
    }
    ++sent;
    bar.Update(reader.offset(), sent);
  }
  if (!reader.error().ok()) {
    bar.Finish();
    std::cerr << "viwid replay: warning: " << reader.error().message
              << " — replayed what came before it\n";
  }
  if (fast) flow.Drain(sent);
  bar.Finish();
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::printf("replayed %llu messages in %.2f s (%.0f msg/s)",
              static_cast<unsigned long long>(sent), elapsed, elapsed > 0 ? sent / elapsed : 0.0);
  if (skipped_output)
    std::printf(", skipped %llu output messages", static_cast<unsigned long long>(skipped_output));
  if (skipped_invalid)
    std::printf(", skipped %llu invalid messages",
                static_cast<unsigned long long>(skipped_invalid));
  std::printf("\n");
  if (fast) {
    std::printf("daemon: received %llu, rejected %llu, dropped %llu (%llu status requests)\n",
                static_cast<unsigned long long>(flow.received()),
                static_cast<unsigned long long>(flow.rejected()),
                static_cast<unsigned long long>(flow.dropped()),
                static_cast<unsigned long long>(flow.status_requests()));
    if (flow.dropped() > 0) {
      throw std::runtime_error("the daemon dropped " + std::to_string(flow.dropped()) +
                               " messages (another producer, or a queue smaller than --window)");
    }
  }
  return reader.error().ok() ? 0 : 1;
}

}  // namespace viwid::tool
