// Runs a `viwid` subcommand in process, as the shell would: Viwid({"eval", ...}).
#pragma once

#include <string>
#include <vector>

#include "viwid/tool/commands.h"

namespace viwid::tool::testing {

inline int Viwid(std::vector<std::string> args) {
  args.insert(args.begin(), "viwid");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return RunCommand(static_cast<int>(argv.size()), argv.data());
}

}  // namespace viwid::tool::testing
