// glog for the command-line tools: the libraries they run in process (the
// estimator, Ceres inside it, the daemon's pipeline) log through glog, and
// without InitGoogleLogging glog writes "Logging before InitGoogleLogging() is
// written to STDERR" and every warning (Ceres' "Jacobian matrix is rank
// deficient", ...) into the middle of the tool's output.
//
// InitToolLogging makes that library chatter quiet and counted: only FATAL
// (a CHECK failure, which aborts) is printed, no log files are written, and a
// sink counts every message by severity and by where it was logged
// (file:line), so a tool can report them in its summary. ERROR is counted too:
// Ceres logs a rank-deficient Jacobian at ERROR in some of its code paths
// (WARNING in others), and the estimator handles it (a fallback covariance);
// the tools report their own failures as messages and exit status. At
// verbosity > 0 (`viwid -v ...`, or glog's own GLOG_v=1) everything from INFO
// on goes to stderr as glog formats it.
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace viwid::tool {

// Call once at the top of main, before any library logs. `verbosity` > 0
// shows the library messages; glog's FLAGS_v (GLOG_v) counts as well. A
// summary of the messages nobody reported (ReportLibraryLogs) is written to
// stderr at exit. Idempotent.
void InitToolLogging(const char* argv0, int verbosity = 0);

// The messages logged since InitToolLogging (all zero without it).
struct LibraryLogCounts {
  uint64_t info = 0, warnings = 0, errors = 0;
  struct Site {
    uint64_t count = 0;
    std::string first_message;  // the first message from there (up to 100 characters)
  };
  std::map<std::string, Site> warning_sites;  // "file.cc:123" of WARNING and above
  bool shown = false;                         // printed on stderr (verbosity > 0)
};
LibraryLogCounts LibraryLogs();

// Lines for a tool's summary ("" when there were no warnings or errors):
//   library log: 12 warning(s), 0 error(s) (not shown; viwid -v shows them)
//     12 x covariance_impl.cc:612 Jacobian matrix is rank deficient. ...
// Marks them reported, so the exit summary stays silent.
std::string ReportLibraryLogs();

}  // namespace viwid::tool
