// viwid status [--endpoint URL | --config FILE] [--json]
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include "viwid/client/control.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/daemon_options.h"
#include "viwid/tool/tum.h"
#include "viwid/tool/turn_report.h"

namespace viwid::tool {
namespace {

std::string Join(const google::protobuf::Map<std::string, uint64_t>& m) {
  if (m.empty()) return "(none)";
  std::map<std::string, uint64_t> sorted(m.begin(), m.end());
  std::ostringstream out;
  const char* sep = "";
  for (const auto& [k, v] : sorted) {
    out << sep << k << " " << v;
    sep = ", ";
  }
  return out.str();
}

// A compact human-readable summary; --json has every field.
std::string Summary(const v1::Status& s) {
  char buf[256];
  std::ostringstream out;
  std::snprintf(buf, sizeof(buf), "viwidd %s, up %.1f s\n", s.version().c_str(), s.uptime_s());
  out << buf;
  out << "received: " << Join(s.received()) << "\n";
  out << "rejected: " << Join(s.rejected()) << "\n";
  out << "dropped:  " << Join(s.dropped()) << "\n";
  out << "queues:   " << Join(s.queue_depth()) << "\n";
  const v1::SolveTiming& t = s.solve();
  std::snprintf(buf, sizeof(buf),
                "solves:   %llu (%llu failed); ms last %.2f, median %.2f, p99 %.2f, max %.2f\n",
                static_cast<unsigned long long>(t.count()),
                static_cast<unsigned long long>(t.failures()), t.last_ms(), t.median_ms(),
                t.p99_ms(), t.max_ms());
  out << buf;
  std::snprintf(buf, sizeof(buf), "window:   %u keyframes over %.1f s, prior dimension %u\n",
                s.window_keyframes(), s.window_span_s(), s.prior_dimension());
  out << buf;
  std::snprintf(buf, sizeof(buf), "APs:      %u known, %u active; frontend bearings %llu\n",
                s.num_aps(), s.num_aps_active(),
                static_cast<unsigned long long>(s.bearings_emitted()));
  out << buf;
  out << "sensor time: "
      << (s.has_last_sensor_time_ns() ? FormatNsAsSeconds(s.last_sensor_time_ns())
                                      : std::string("-"))
      << " s\n";
  out << "state dir: " << s.state_dir();
  if (s.last_checkpoint_unix_ns() > 0) {
    const double age =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() -
        static_cast<double>(s.last_checkpoint_unix_ns()) * 1e-9;
    std::snprintf(buf, sizeof(buf), ", last checkpoint %.0f s ago", age);
    out << buf;
  }
  if (!s.checkpoint_error().empty()) out << ", checkpoint error: " << s.checkpoint_error();
  out << "\n";
  if (s.peak_rss_bytes() > 0) {
    std::snprintf(buf, sizeof(buf), "peak RSS: %.1f MB\n", s.peak_rss_bytes() / 1048576.0);
    out << buf;
  }
  out << FormatTurnConsistency(s.turn_consistency());
  out << "counters: " << Join(s.counters()) << "\n";
  return out.str();
}

}  // namespace

int CmdStatus(int argc, char** argv) {
  ArgParser p("status", "[--endpoint URL | --config FILE] [--json]",
              "Asks a daemon for its status over the control socket and prints it:\n"
              "counters of received, rejected and dropped messages, queue depths, solve\n"
              "timings, window, APs, uptime, version. Exit status 1 when the daemon does\n"
              "not answer.");
  AddDaemonOptions(p, "the daemon's control endpoint (default: the daemon's default)");
  p.AddFlag("json", "print every field as JSON");
  p.AddFlag("text", "print every field in protobuf text format");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  client::ControlOptions co;
  co.socket = DaemonSocketOptions(p);
  co.timeout_ms = TimeoutMs(p);
  client::ControlClient control(EndpointOr(p, DaemonEndpoints(p).control), co);
  const auto status = control.Status();
  if (!status) throw std::runtime_error(status.error());
  std::string out;
  if (p.GetFlag("json")) {
    google::protobuf::util::JsonPrintOptions jo;
    jo.add_whitespace = true;
    jo.always_print_primitive_fields = true;
    jo.preserve_proto_field_names = true;
    if (!google::protobuf::util::MessageToJsonString(*status, &out, jo).ok()) {
      throw std::runtime_error("cannot print the status as JSON");
    }
  } else if (p.GetFlag("text")) {
    google::protobuf::TextFormat::PrintToString(*status, &out);
  } else {
    out = Summary(*status);
  }
  std::cout << out;
  return 0;
}

}  // namespace viwid::tool
