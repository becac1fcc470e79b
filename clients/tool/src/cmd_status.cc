// viwid status [--endpoint URL | --config FILE] [--json]
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>

#include <iostream>

#include "viwid/client/control.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/daemon_options.h"

namespace viwid::tool {

int CmdStatus(int argc, char** argv) {
  ArgParser p("status", "[--endpoint URL | --config FILE] [--json]",
              "Asks a daemon for its status over the control socket and prints it:\n"
              "counters of received, rejected and dropped messages, queue depths, solve\n"
              "timings, window, APs, uptime, version. Exit status 1 when the daemon does\n"
              "not answer.");
  AddDaemonOptions(p, "the daemon's control endpoint (default: the daemon's default)");
  p.AddFlag("json", "print JSON instead of protobuf text format");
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
  } else {
    google::protobuf::TextFormat::PrintToString(*status, &out);
  }
  std::cout << out;
  return 0;
}

}  // namespace viwid::tool
