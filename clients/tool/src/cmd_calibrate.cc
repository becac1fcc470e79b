// viwid calibrate R --output CAL [--config C] (--groundtruth GT.tum --aps-truth T.csv |
// --bearing-rad A)
// viwid calibrate R --detect-layout [--output SNIPPET] ...: which antenna order matches the CSI.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include <google/protobuf/text_format.h>

#include "viwid/csi/array_presets.h"
#include "viwid/csi/calibration.h"
#include "viwid/csi/calibration_estimate.h"
#include "viwid/csi/layout_detect.h"
#include "viwid/daemon/pipeline_options.h"
#include "viwid/daemon/translate.h"
#include "viwid/io/recording.h"
#include "viwid/io/validate.h"
#include "viwid/tool/ap_map_io.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/daemon_options.h"
#include "viwid/tool/eval.h"
#include "viwid/tool/tum.h"

namespace viwid::tool {
namespace {

// Direction of `ap` in the array frame at `world_T_array`, (-pi, pi].
double AzimuthInArray(const Eigen::Isometry3d& world_T_array, const Eigen::Vector3d& ap) {
  const Eigen::Vector3d d = world_T_array.inverse() * ap;
  return std::atan2(d.y(), d.x());
}

double Degrees(double rad) { return rad * 180.0 / M_PI; }

// The layout enum whose geometry is exactly these positions, if any: the
// snippet then names the hardware instead of listing coordinates.
std::optional<v1::ArrayConfig::Layout> PresetWithPositions(const std::vector<Eigen::Vector2d>& xy) {
  const std::pair<v1::ArrayConfig::Layout, csi::ArrayGeometry> presets[] = {
      {v1::ArrayConfig::SQUARE_19MM, csi::ArrayGeometry::Square19mm()},
      {v1::ArrayConfig::WIROS_SQUARE, csi::WirosSquare19mm()},
      {v1::ArrayConfig::WIROS_LINEAR, csi::WirosLinear26mm()},
      {v1::ArrayConfig::WIROS_LINEAR_SEQUENTIAL, csi::WirosLinear26mmSequential()}};
  for (const auto& [layout, g] : presets) {
    if (g.num_antennas() != static_cast<int>(xy.size())) continue;
    bool same = true;
    for (size_t m = 0; m < xy.size() && same; ++m) same = (g.positions()[m] - xy[m]).norm() < 1e-9;
    if (same) return layout;
  }
  return std::nullopt;
}

std::string DescribeCandidate(const csi::LayoutCandidate& c) {
  std::ostringstream o;
  o << "order";
  for (int i : c.order) o << ' ' << i;
  if (c.mirrored) o << " mirrored";
  if (auto preset = PresetWithPositions(c.positions)) {
    o << " (" << v1::ArrayConfig::Layout_Name(*preset) << ")";
  }
  return o.str();
}

// The configured array block with the candidate's geometry (mounting kept).
std::string ArraySnippet(const v1::ArrayConfig& configured, const csi::LayoutCandidate& c) {
  v1::ArrayConfig a = configured;
  a.clear_antenna_xy();
  a.clear_num_antennas();
  a.clear_linear_spacing_m();
  if (auto preset = PresetWithPositions(c.positions)) {
    a.set_layout(*preset);
  } else {
    a.set_layout(v1::ArrayConfig::CUSTOM);
    for (const Eigen::Vector2d& p : c.positions) {
      // Micrometres: round-off of the permuted positions stays out of the file.
      a.add_antenna_xy(std::round(p.x() * 1e6) / 1e6);
      a.add_antenna_xy(std::round(p.y() * 1e6) / 1e6);
    }
  }
  // Zero mounting fields are the defaults: left out of the snippet.
  if (a.mount_x_m() == 0) a.clear_mount_x_m();
  if (a.mount_y_m() == 0) a.clear_mount_y_m();
  if (a.mount_z_m() == 0) a.clear_mount_z_m();
  if (a.mount_roll_rad() == 0) a.clear_mount_roll_rad();
  if (a.mount_pitch_rad() == 0) a.clear_mount_pitch_rad();
  if (a.mount_yaw_rad() == 0) a.clear_mount_yaw_rad();
  std::string body;
  google::protobuf::TextFormat::Printer printer;
  printer.SetInitialIndentLevel(1);
  printer.SetUseShortRepeatedPrimitives(true);  // antenna_xy: [x0, y0, ...]
  printer.PrintToString(a, &body);
  return "array {\n" + body + "}\n";
}

// --detect-layout: prints the ranking and the snippet; writes it to --output.
int ReportLayout(const csi::LayoutDetection& d, const v1::ArrayConfig& configured,
                 const std::string& output) {
  if (!d.error.empty()) throw std::runtime_error("layout detection: " + d.error);
  const csi::LayoutCandidate& best = d.ranked.front();
  std::printf("layout detection: %d packets with a known bearing, %zu distinct antenna orders\n",
              d.packets, d.ranked.size());
  std::printf("  configured  %-40s median %6.1f deg, p90 %6.1f deg (%d bearings)\n",
              DescribeCandidate(d.configured).c_str(), Degrees(d.configured.median_error_rad),
              Degrees(d.configured.p90_error_rad), d.configured.bearings);
  for (size_t i = 0; i < std::min<size_t>(5, d.ranked.size()); ++i) {
    const csi::LayoutCandidate& c = d.ranked[i];
    std::printf("  %-10s  %-40s median %6.1f deg, p90 %6.1f deg\n", i == 0 ? "best" : "",
                DescribeCandidate(c).c_str(), Degrees(c.median_error_rad), Degrees(c.p90_error_rad));
  }
  // A capture from too few directions fits several orders (one bearing
  // cannot tell a square's orders apart): say so rather than pick one.
  const double close_rad = best.median_error_rad + 2.0 * M_PI / 180.0;
  const auto close = std::count_if(d.ranked.begin(), d.ranked.end(), [&](const auto& c) {
    return c.median_error_rad <= close_rad;
  });
  if (close > 1) {
    std::printf(
        "WARNING: %ld orders fit within 2 deg of the best: this capture does not tell them "
        "apart; record bearings from more directions (turn the robot) and run again\n",
        static_cast<long>(close));
  }
  if (best.identity()) {
    std::printf("the configured layout fits best; nothing to change\n");
  } else {
    std::printf("the configured layout does NOT fit: use this instead\n");
  }
  const std::string snippet = ArraySnippet(configured, best);
  std::fputs(snippet.c_str(), stdout);
  if (!output.empty()) {
    std::ofstream f(output);
    f << "# viwid calibrate --detect-layout: best of " << d.ranked.size()
      << " antenna orders, median bearing error " << Degrees(best.median_error_rad)
      << " deg (configured: " << Degrees(d.configured.median_error_rad) << " deg)\n"
      << snippet;
    if (!f.good()) throw std::runtime_error("cannot write " + output);
    std::printf("wrote %s\n", output.c_str());
  }
  return 0;
}

}  // namespace

int CmdCalibrate(int argc, char** argv) {
  ArgParser p("calibrate",
              "R --output CAL [--config C] (--groundtruth GT.tum --aps-truth T.csv | "
              "--bearing-rad A [--ap ID])",
              "Estimates the receive chain's phase/gain correction of the antenna array from\n"
              "the CSI packets in recording R whose true bearing is known, with the CSI\n"
              "frontend's estimator, and writes a calibration file for the daemon's\n"
              "frontend.calibration_file. True bearings come either from a ground-truth\n"
              "trajectory and the true AP positions (the array mounting from --config), or,\n"
              "for a static capture, from one known bearing (--bearing-rad, array frame).\n"
              "--detect-layout instead tries every antenna order and mirror of the\n"
              "configured geometry on the same packets, prints each one's median bearing\n"
              "error beside the configured one's, and the array block of the best (written\n"
              "to --output if given).");
  p.AddPositional("R", "recording with CSI packets");
  p.AddOption("output", "CAL", "calibration file to write (required)");
  p.AddOption("config", "C", "the daemon's configuration (array geometry and mounting)");
  p.AddOption("groundtruth", "GT.tum", "true body poses during the capture");
  p.AddOption("aps-truth", "T.csv", "true AP positions (ap_id,x,y,z)");
  p.AddOption("bearing-rad", "A", "the one true bearing of a static capture, array frame");
  p.AddOption("ap", "ID", "with --bearing-rad: use only this transmitter's packets");
  p.AddFlag("per-subcarrier", "estimate one gain per antenna and subcarrier");
  p.AddFlag("detect-layout", "find the antenna order and mirror that fit the CSI best");
  p.AddOption("max-packets", "N", "use at most N packets", "20000");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  const bool detect = p.GetFlag("detect-layout");
  if (!detect && !p.Has("output")) throw UsageError("--output is required");
  const bool fixed = p.Has("bearing-rad");
  if (fixed == (p.Has("groundtruth") || p.Has("aps-truth"))) {
    throw UsageError("give either --groundtruth with --aps-truth, or --bearing-rad");
  }
  if (!fixed && !(p.Has("groundtruth") && p.Has("aps-truth"))) {
    throw UsageError("--groundtruth and --aps-truth go together");
  }
  const v1::DaemonConfig config = DaemonConfigOption(p);
  std::string error;
  daemon::PipelineOptions options;
  if (!daemon::MakePipelineOptions(config, &options, &error)) {
    throw std::runtime_error("configuration: " + error);
  }
  Trajectory gt;
  std::map<std::string, Eigen::Vector3d> aps;
  if (!fixed) {
    gt = ReadTum(p.Get("groundtruth"));
    for (const ApPosition& a : ReadApCsv(p.Get("aps-truth"))) aps[a.id] = a.position;
  }
  const double fixed_bearing = fixed ? p.GetDouble("bearing-rad") : 0.0;
  const int64_t max_packets = p.GetInt("max-packets");

  io::RecordingReader reader;
  if (!reader.Open(p.Get("R"))) throw std::runtime_error(reader.error().message);
  std::vector<csi::CalibrationSample> samples;
  int channel = 0;
  size_t skipped = 0;
  v1::Envelope e;
  while (reader.Next(&e) && static_cast<int64_t>(samples.size()) < max_packets) {
    if (!e.has_csi() || !io::ValidateEnvelope(e).ok()) continue;
    const v1::CsiPacket& c = e.csi();
    csi::CalibrationSample s;
    if (!daemon::ToCsiPacket(c, &s.packet, &error)) {
      ++skipped;
      continue;
    }
    if (fixed) {
      if (p.Has("ap") && c.transmitter_mac() != p.Get("ap")) continue;
      s.true_azimuth_rad = fixed_bearing;
    } else {
      auto ap = aps.find(c.transmitter_mac());
      Eigen::Isometry3d body;
      if (ap == aps.end() || !InterpolatePose(gt, c.timestamp_ns(), 0.5, &body)) {
        ++skipped;
        continue;
      }
      s.true_azimuth_rad = AzimuthInArray(body * options.array.body_T_array, ap->second);
    }
    if (channel == 0) channel = static_cast<int>(c.channel());
    samples.push_back(std::move(s));
  }
  if (!reader.error().ok()) throw std::runtime_error(reader.error().message);
  if (samples.empty()) throw std::runtime_error("no usable CSI packets with a known bearing");
  auto geometry = daemon::BuildArrayGeometry(options.array, channel, &error);
  if (!geometry) throw std::runtime_error(error);
  if (detect) {
    // The frontend as the daemon runs it (its options, its calibration).
    const csi::LayoutDetection d =
        csi::DetectLayout(*geometry, samples, options.frontend, options.calibration);
    return ReportLayout(d, config.array(), p.Get("output"));
  }
  csi::CalibrationEstimateOptions eo;
  eo.per_subcarrier = p.GetFlag("per-subcarrier");
  eo.nexmon_subband_fix = config.frontend().nexmon_subband_fix();
  const csi::CalibrationEstimate est = csi::EstimateCalibration(*geometry, samples, eo);
  if (!est.calibration) throw std::runtime_error("calibration failed: " + est.error);
  if (!csi::SaveCalibration(*est.calibration, p.Get("output"), &error)) {
    throw std::runtime_error(error);
  }
  std::printf(
      "wrote %s from %d packets in %d groups (%d rejected, %zu without a known bearing); "
      "phase spread %.1f deg\n",
      p.Get("output").c_str(), est.packets_used, est.groups, est.packets_rejected, skipped,
      est.phase_spread_rad * 180.0 / M_PI);
  return 0;
}

}  // namespace viwid::tool
