// PNG plots of an evaluation, drawn by matplotlib in a /usr/bin/python3
// child process (Debian's python3-matplotlib; $VIWID_PYTHON overrides the
// interpreter). The script is compiled into the tool.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "viwid/tool/eval.h"
#include "viwid/tool/tum.h"

namespace viwid::tool {

struct PlotInputs {
  const Trajectory* groundtruth = nullptr;
  const Trajectory* estimate = nullptr;
  const Trajectory* odometry = nullptr;  // optional
  const TrajectoryResult* estimate_result = nullptr;
  const TrajectoryResult* odometry_result = nullptr;      // optional
  const std::vector<ApPosition>* aps_truth = nullptr;     // optional
  const std::vector<ApPosition>* aps_estimate = nullptr;  // optional
};

// Writes plot_data.json and the PNGs into `dir` (created if missing).
// Returns the PNG paths. Throws std::runtime_error when Python or matplotlib
// fails (its stderr is passed through).
std::vector<std::string> WritePlots(const std::string& dir, const PlotInputs& in);

// Runs argv[0] with arguments, waits, returns its exit status (-1 if it could
// not be started). stdout/stderr are inherited.
int RunProcess(const std::vector<std::string>& argv);

}  // namespace viwid::tool
