#include "viwid/tool/logging.h"

#include <glog/logging.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <mutex>

namespace viwid::tool {
namespace {

// Counts what the libraries log. glog calls send() from whichever thread
// logged, with its own locks held (no LOG in here).
class CountingSink : public google::LogSink {
 public:
  using google::LogSink::send;
  void send(google::LogSeverity severity, const char* /*full_filename*/, const char* base_filename,
            int line, const google::LogMessageTime& /*time*/, const char* message,
            size_t message_len) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (severity < google::GLOG_WARNING) {
      ++counts_.info;
      return;
    }
    ++(severity == google::GLOG_WARNING ? counts_.warnings : counts_.errors);
    LibraryLogCounts::Site& site =
        counts_.warning_sites[std::string(base_filename) + ":" + std::to_string(line)];
    if (site.count++ == 0) site.first_message.assign(message, std::min<size_t>(message_len, 100));
  }

  LibraryLogCounts Counts() {
    std::lock_guard<std::mutex> lock(mutex_);
    return counts_;
  }
  void SetShown(bool shown) {
    std::lock_guard<std::mutex> lock(mutex_);
    counts_.shown = shown;
  }
  // True the first time only.
  bool TakeReport() {
    std::lock_guard<std::mutex> lock(mutex_);
    const bool first = !reported_;
    reported_ = true;
    return first;
  }

 private:
  std::mutex mutex_;
  LibraryLogCounts counts_;
  bool reported_ = false;
};

struct State {
  std::once_flag once;
  bool initialized = false;
  CountingSink sink;
};

State& GetState() {
  static State state;
  return state;
}

std::string Format(const LibraryLogCounts& c) {
  if (c.warnings + c.errors == 0) return "";
  std::string out = "library log: " + std::to_string(c.warnings) + " warning(s), " +
                    std::to_string(c.errors) + " error(s)" +
                    (c.shown ? " (shown above)\n" : " (not shown; viwid -v shows them)\n");
  for (const auto& [where, site] : c.warning_sites) {
    out += "  " + std::to_string(site.count) + " x " + where + " " + site.first_message + "\n";
  }
  return out;
}

void ReportAtExit() {
  State& s = GetState();
  google::RemoveLogSink(&s.sink);
  if (!s.sink.TakeReport()) return;
  const std::string text = Format(s.sink.Counts());
  if (!text.empty()) std::fputs(text.c_str(), stderr);
}

}  // namespace

void InitToolLogging(const char* argv0, int verbosity) {
  State& s = GetState();
  std::call_once(s.once, [&] {
    const bool verbose = verbosity > 0 || FLAGS_v > 0;
    FLAGS_logtostderr = false;
    FLAGS_alsologtostderr = false;
    // Library chatter (Ceres' rank-deficiency messages come at WARNING or
    // ERROR) stays off the tool's output, counted; FATAL aborts and is shown.
    FLAGS_stderrthreshold = verbose ? google::GLOG_INFO : google::GLOG_FATAL;
    if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging(argv0);
    for (google::LogSeverity sev :
         {google::GLOG_INFO, google::GLOG_WARNING, google::GLOG_ERROR, google::GLOG_FATAL}) {
      google::SetLogDestination(sev, "");  // "" = no log file for this severity
    }
    s.sink.SetShown(verbose);
    google::AddLogSink(&s.sink);
    s.initialized = true;
    std::atexit(ReportAtExit);
  });
}

LibraryLogCounts LibraryLogs() {
  State& s = GetState();
  return s.initialized ? s.sink.Counts() : LibraryLogCounts{};
}

std::string ReportLibraryLogs() {
  State& s = GetState();
  if (!s.initialized) return "";
  s.sink.TakeReport();
  return Format(s.sink.Counts());
}

}  // namespace viwid::tool
