#include "viwid/tool/rosbag_import.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "viwid/io/temp_dir.h"
#include "viwid/tool/errors.h"
#include "viwid/tool/plots.h"
#include "viwid/tool/text.h"

namespace viwid::tool {

extern const char kRosbagScript[];

namespace {

// The reader's exit statuses (rosbag_import.py).
constexpr int kReaderInputError = 2;
constexpr int kReaderNoRosbag = 3;

std::string ReaderPython() {
  const char* py = std::getenv("VIWID_PYTHON");
  return py && *py ? py : "/usr/bin/python3";
}

// Runs the embedded reader with `args` after the bag; throws on failure.
void RunRosbagReader(const std::string& bag, const std::vector<std::string>& args) {
  io::TempDir script_dir("viwid-rosbag-reader-");
  const std::string script = script_dir.path() + "/rosbag_import.py";
  WriteFileText(script, kRosbagScript);
  const std::string python = ReaderPython();
  std::vector<std::string> argv = {python, script, bag};
  argv.insert(argv.end(), args.begin(), args.end());
  const int rc = RunProcess(argv);
  if (rc == 0) return;
  if (rc == kReaderInputError) throw InputError(bag + ": cannot import the bag (reason above)");
  if (rc == kReaderNoRosbag) {
    throw InputError("--rosbag needs Debian's python3-rosbag: apt-get install python3-rosbag");
  }
  if (rc < 0) throw InputError("--rosbag: cannot start " + python);
  throw InputError("--rosbag: the bag reader (" + python + ") failed with exit status " +
                   std::to_string(rc));
}

}  // namespace

void ListRosbagTopics(const std::string& bag) { RunRosbagReader(bag, {"--list-topics"}); }

RosbagFiles ConvertRosbag(const RosbagOptions& o, const std::string& dir) {
  std::vector<std::string> args = {"--output-dir", dir};
  for (const std::string& t : o.csi_topics) {
    args.push_back("--csi-topic");
    args.push_back(t);
  }
  if (!o.odometry_topic.empty()) {
    args.push_back("--odometry-topic");
    args.push_back(o.odometry_topic);
  }
  RunRosbagReader(o.bag, args);
  RosbagFiles files;
  files.odometry_tum = dir + "/odometry.tum";
  if (!std::filesystem::exists(files.odometry_tum)) {
    throw InputError(o.bag + ": the bag reader wrote no odometry");
  }
  // The reader numbers its CSI files 0, 1, ... without gaps.
  for (int i = 0;; ++i) {
    const std::string f = dir + "/csi-" + std::to_string(i) + ".npz";
    if (!std::filesystem::exists(f)) break;
    files.csi_npz.push_back(f);
  }
  return files;
}

}  // namespace viwid::tool
