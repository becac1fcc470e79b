// SIGINT/SIGTERM as a request to stop, for the commands that run until told
// (record, view, nexmon): they finish their files and sockets properly instead of
// dying mid-write.
#pragma once

namespace viwid::tool {

// Installs the handlers (once per process is enough; calling again is harmless).
void InstallStopSignals();
// True once SIGINT or SIGTERM arrived.
bool StopRequested();

}  // namespace viwid::tool
