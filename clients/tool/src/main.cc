// The `viwid` command-line tool: dispatches to the subcommands.
// `viwid -v <command> ...` (or --verbose) shows the libraries' log messages
// (viwid/tool/logging.h); without it they are counted, not printed.
#include <cstring>

#include "viwid/tool/commands.h"
#include "viwid/tool/logging.h"

int main(int argc, char** argv) {
  int verbosity = 0;
  if (argc > 1 && (std::strcmp(argv[1], "-v") == 0 || std::strcmp(argv[1], "--verbose") == 0)) {
    verbosity = 1;
    argv[1] = argv[0];  // drop the option: RunCommand sees "viwid <command> ..."
    ++argv;
    --argc;
  }
  viwid::tool::InitToolLogging(argv[0], verbosity);
  return viwid::tool::RunCommand(argc, argv);
}
