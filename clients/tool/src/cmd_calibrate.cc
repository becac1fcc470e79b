// viwid calibrate R --output CAL [--config C] (--groundtruth GT.tum --aps-truth T.csv |
// --bearing-rad A)
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>

#include "viwid/csi/calibration.h"
#include "viwid/csi/calibration_estimate.h"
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
              "for a static capture, from one known bearing (--bearing-rad, array frame).");
  p.AddPositional("R", "recording with CSI packets");
  p.AddOption("output", "CAL", "calibration file to write (required)");
  p.AddOption("config", "C", "the daemon's configuration (array geometry and mounting)");
  p.AddOption("groundtruth", "GT.tum", "true body poses during the capture");
  p.AddOption("aps-truth", "T.csv", "true AP positions (ap_id,x,y,z)");
  p.AddOption("bearing-rad", "A", "the one true bearing of a static capture, array frame");
  p.AddOption("ap", "ID", "with --bearing-rad: use only this transmitter's packets");
  p.AddFlag("per-subcarrier", "estimate one gain per antenna and subcarrier");
  p.AddOption("max-packets", "N", "use at most N packets", "20000");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  if (!p.Has("output")) throw UsageError("--output is required");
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
