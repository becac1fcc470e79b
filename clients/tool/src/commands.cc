#include "viwid/tool/commands.h"

#include <cstring>
#include <iostream>

#include "viwid/io/version.h"
#include "viwid/tool/args.h"

namespace viwid::tool {

const std::vector<CommandInfo>& Commands() {
  static const std::vector<CommandInfo> kCommands = {
      {"simulate", "write a recording (and ground truth) of a simulated scenario", CmdSimulate},
      {"replay", "send a recording to a daemon (real time, --speed X or --fast)", CmdReplay},
      {"record", "write what a daemon publishes to a recording and a TUM file", CmdRecord},
      {"import", "turn TUM odometry, bearings CSV, .npz CSI and nexmon pcaps into a recording",
       CmdImport},
      {"nexmon", "bridge nexmon_csi's live UDP frames to a daemon", CmdNexmon},
      {"run", "run a recording through the in-process pipeline (no daemon)", CmdRun},
      {"eval", "compare an estimated trajectory (and APs) with ground truth", CmdEval},
      {"calibrate", "estimate the array's phase calibration from known bearings", CmdCalibrate},
      {"status", "print a daemon's status", CmdStatus},
      {"view", "a live view in the browser of a daemon or a recording", CmdView},
      {"map", "print, save or load a daemon's AP map", CmdMap},
      {"keygen", "write a CurveZMQ key pair (for remote access to a daemon)", CmdKeygen},
  };
  return kCommands;
}

namespace {

void PrintOverview(std::ostream& out) {
  out << "usage: viwid [-v] <command> [options]   (viwid <command> --help for its options;\n"
         "       -v prints the libraries' log messages, which are otherwise counted)\n\n"
         "viwid "
      << io::Version() << " — WiFi-bearing + odometry SLAM tools\n\ncommands:\n";
  for (const CommandInfo& c : Commands()) {
    out << "  " << c.name << std::string(12 - std::strlen(c.name), ' ') << c.summary << "\n";
  }
}

}  // namespace

int RunCommand(int argc, char** argv) {
  if (argc < 2) {
    PrintOverview(std::cerr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "-h" || name == "--help" || name == "help") {
    PrintOverview(std::cout);
    return 0;
  }
  if (name == "--version" || name == "version") {
    std::cout << "viwid " << io::Version() << "\n";
    return 0;
  }
  for (const CommandInfo& c : Commands()) {
    if (name != c.name) continue;
    try {
      return c.run(argc, argv);
    } catch (const UsageError& e) {
      std::cerr << "viwid " << name << ": " << e.what() << "\n(see viwid " << name << " --help)\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "viwid " << name << ": error: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "viwid: unknown command '" << name << "'\n\n";
  PrintOverview(std::cerr);
  return 2;
}

}  // namespace viwid::tool
