#include "viwid/tool/plots.h"

#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "viwid/tool/json.h"
#include "viwid/tool/text.h"

extern char** environ;

namespace viwid::tool {

extern const char kPlotScript[];

namespace {

void XyArray(JsonWriter& j, const Trajectory& t) {
  j.BeginArray();
  // Plots need no more than ~20k points; decimate long trajectories.
  const size_t step = t.size() > 20000 ? t.size() / 20000 : 1;
  for (size_t i = 0; i < t.size(); i += step) {
    j.NumberArray({t[i].pose.translation().x(), t[i].pose.translation().y()});
  }
  j.EndArray();
}

void ErrorSeries(JsonWriter& j, const TrajectoryResult& r) {
  j.BeginObject();
  std::vector<double> ts;
  ts.reserve(r.unaligned.errors.t_ns.size());
  for (int64_t t : r.unaligned.errors.t_ns) ts.push_back(static_cast<double>(t) * 1e-9);
  j.Key("t_s").NumberArray(ts);
  j.Key("xy_m").NumberArray(r.unaligned.errors.trans_xy_m);
  j.EndObject();
}

void Aps(JsonWriter& j, const std::vector<ApPosition>& aps) {
  j.BeginArray();
  for (const ApPosition& a : aps) {
    j.BeginArray().String(a.id).Number(a.position.x()).Number(a.position.y()).EndArray();
  }
  j.EndArray();
}

void MakeDirs(const std::string& dir) {
  std::string partial;
  for (size_t i = 0; i <= dir.size(); ++i) {
    if (i == dir.size() || dir[i] == '/') {
      if (!partial.empty() && ::mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) {
        throw std::runtime_error("cannot create directory '" + partial +
                                 "': " + std::strerror(errno));
      }
    }
    if (i < dir.size()) partial += dir[i];
  }
}

}  // namespace

int RunProcess(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> WritePlots(const std::string& dir, const PlotInputs& in) {
  MakeDirs(dir);
  JsonWriter j;
  j.BeginObject();
  j.Key("t0_s").Number(
      in.groundtruth->empty() ? 0.0 : static_cast<double>(in.groundtruth->front().t_ns) * 1e-9);
  j.Key("groundtruth_xy");
  XyArray(j, *in.groundtruth);
  j.Key("estimate_xy");
  XyArray(j, *in.estimate);
  if (in.odometry) {
    j.Key("odometry_xy");
    XyArray(j, *in.odometry);
  }
  j.Key("estimate_error");
  ErrorSeries(j, *in.estimate_result);
  if (in.odometry_result) {
    j.Key("odometry_error");
    ErrorSeries(j, *in.odometry_result);
  }
  if (in.aps_truth) {
    j.Key("aps_truth");
    Aps(j, *in.aps_truth);
  }
  if (in.aps_estimate) {
    j.Key("aps_estimate");
    Aps(j, *in.aps_estimate);
  }
  j.EndObject();
  const std::string data = dir + "/plot_data.json";
  const std::string script = dir + "/viwid_plots.py";
  WriteFileText(data, j.str());
  WriteFileText(script, kPlotScript);
  const char* py = std::getenv("VIWID_PYTHON");
  const std::string python = py && *py ? py : "/usr/bin/python3";
  const int rc = RunProcess({python, script, data, dir});
  if (rc != 0) {
    throw std::runtime_error("plotting with " + python + " failed (exit " + std::to_string(rc) +
                             "); is python3-matplotlib installed?");
  }
  return {dir + "/trajectory.png", dir + "/error_over_time.png", dir + "/error_cdf.png"};
}

}  // namespace viwid::tool
