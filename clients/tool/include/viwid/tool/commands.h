// The subcommands of `viwid`. Each takes main's argc/argv (argv[1] is the
// subcommand's name, its options start at argv[2]), prints --help on request,
// and returns the process exit status. They throw UsageError for wrong usage
// and InputError / std::runtime_error for everything else; RunCommand turns
// those into a message on stderr and a non-zero status.
#pragma once

#include <string>
#include <vector>

namespace viwid::tool {

int CmdSimulate(int argc, char** argv);
int CmdReplay(int argc, char** argv);
int CmdRecord(int argc, char** argv);
int CmdImport(int argc, char** argv);
int CmdNexmon(int argc, char** argv);
int CmdRun(int argc, char** argv);
int CmdEval(int argc, char** argv);
int CmdCalibrate(int argc, char** argv);
int CmdStatus(int argc, char** argv);
int CmdMap(int argc, char** argv);
int CmdKeygen(int argc, char** argv);
int CmdView(int argc, char** argv);

struct CommandInfo {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);
};
const std::vector<CommandInfo>& Commands();

// Runs the subcommand named by argv[1]: 0 on success, 1 on an error, 2 on
// wrong usage. Messages go to stderr.
int RunCommand(int argc, char** argv);

}  // namespace viwid::tool
