// The `viwid` command-line tool: dispatches to the subcommands.
#include "viwid/tool/commands.h"

int main(int argc, char** argv) { return viwid::tool::RunCommand(argc, argv); }
