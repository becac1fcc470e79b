// viwid eval --groundtruth GT.tum --estimate EST.tum [--odometry O.tum]
//            [--aps-truth T.csv --aps APS.csv] [--json J] [--plots DIR]
#include <iostream>

#include "viwid/tool/ap_map_io.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/eval_report.h"
#include "viwid/tool/plots.h"
#include "viwid/tool/text.h"

namespace viwid::tool {

int CmdEval(int argc, char** argv) {
  ArgParser p("eval",
              "--groundtruth GT.tum --estimate EST.tum [--odometry O.tum] "
              "[--aps-truth T.csv --aps APS.csv] [--json J] [--plots DIR]",
              "Compares an estimated trajectory with ground truth (both TUM):\n"
              "translation and orientation error (median, 90th, 99th percentile) without\n"
              "alignment (the estimate's map frame and the ground truth's frame coincide at\n"
              "the start, as viwid's do), after SE(3) Umeyama alignment (evo's APE --align)\n"
              "and after SE(2) alignment in x-y; relative pose error; AP position errors; the\n"
              "odometry-only baseline beside the estimate. Ground truth is interpolated at\n"
              "the estimate's times.");
  p.AddOption("groundtruth", "GT.tum", "ground truth trajectory (required)");
  p.AddOption("estimate", "EST.tum", "estimated trajectory (required)");
  p.AddOption("odometry", "O.tum", "odometry alone, for the baseline column");
  p.AddOption("aps-truth", "T.csv", "true AP positions (ap_id,x,y,z)");
  p.AddOption("aps", "APS.csv", "estimated AP positions (ap_id,x,y,z)");
  p.AddOption("json", "J", "write the results as JSON");
  p.AddOption("plots", "DIR", "write PNG plots (trajectory, error over time, error CDF)");
  p.AddOption("rpe-delta", "S", "relative pose error between poses this many seconds apart", "1.0");
  p.AddOption("max-gap", "S", "largest ground-truth gap to interpolate across", "0.5");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  if (!p.Has("groundtruth") || !p.Has("estimate")) {
    throw UsageError("--groundtruth and --estimate are required");
  }
  if (p.Has("aps-truth") != p.Has("aps")) throw UsageError("--aps-truth and --aps go together");
  EvalOptions options;
  options.rpe_delta_s = p.GetDouble("rpe-delta");
  options.max_gap_s = p.GetDouble("max-gap");
  // At most a year: beyond it the deltas no longer fit int64 nanoseconds.
  constexpr double kMaxSeconds = 365 * 24 * 3600.0;
  if (!(options.rpe_delta_s > 0 && options.rpe_delta_s <= kMaxSeconds) ||
      !(options.max_gap_s > 0 && options.max_gap_s <= kMaxSeconds)) {
    throw UsageError("--rpe-delta and --max-gap must be positive (at most a year)");
  }

  const Trajectory gt = ReadTum(p.Get("groundtruth"));
  const Trajectory est = ReadTum(p.Get("estimate"));
  Trajectory odo;
  EvalReport report;
  report.estimate = EvaluateTrajectory(gt, est, options);
  if (p.Has("odometry")) {
    odo = ReadTum(p.Get("odometry"));
    report.odometry = EvaluateTrajectory(gt, odo, options);
  }
  std::vector<ApPosition> aps_truth, aps_est;
  if (p.Has("aps")) {
    aps_truth = ReadApCsv(p.Get("aps-truth"));
    aps_est = ReadApCsv(p.Get("aps"));
    report.aps = EvaluateAps(aps_truth, aps_est, report.estimate.se3.alignment);
  }
  std::cout << FormatEvalTable(report);
  if (p.Has("json")) WriteFileText(p.Get("json"), FormatEvalJson(report));
  if (p.Has("plots")) {
    PlotInputs in;
    in.groundtruth = &gt;
    in.estimate = &est;
    in.estimate_result = &report.estimate;
    if (report.odometry) {
      in.odometry = &odo;
      in.odometry_result = &*report.odometry;
    }
    if (report.aps) {
      in.aps_truth = &aps_truth;
      in.aps_estimate = &aps_est;
    }
    const std::vector<std::string> pngs = WritePlots(p.Get("plots"), in);
    std::cout << "plots:";
    for (const std::string& f : pngs) std::cout << " " << f;
    std::cout << "\n";
  }
  return 0;
}

}  // namespace viwid::tool
