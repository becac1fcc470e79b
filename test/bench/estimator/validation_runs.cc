#include "validation_runs.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "viwid/io/recording.h"
#include "viwid/sim/scenario.h"
#include "viwid/tool/ap_map_io.h"
#include "viwid/tool/convert.h"
#include "viwid/tool/importer.h"
#include "viwid/tool/simulate.h"

namespace viwid::est::bench {

namespace fs = std::filesystem;

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool MetaNamesLinearArray(const std::string& meta_json) {
  static const std::regex kLinear(R"re(["']type["']\s*:\s*["']linear["'])re");
  return std::regex_search(meta_json, kLinear);
}

BenchRun LoadValidationDir(const std::string& dir, const std::string& ambiguous) {
  BenchRun run;
  run.source = "validation";
  run.name = fs::path(dir).lexically_normal().filename().string();
  if (run.name.empty()) run.name = fs::path(dir).lexically_normal().parent_path().filename().string();
  run.groundtruth = tool::ReadTum(dir + "/groundtruth.tum");
  run.odometry = tool::ReadTum(dir + "/odometry.tum");
  // What `viwid import --odometry O --bearings B [--front-back-ambiguous]` writes.
  tool::ImportOptions opt;
  opt.odometry_tum = dir + "/odometry.tum";
  opt.bearings_csv = dir + "/bearings.csv";
  opt.bearings_front_back_ambiguous =
      ambiguous == "yes" ||
      (ambiguous == "auto" &&
       MetaNamesLinearArray(ReadText(dir + "/meta.json")));
  opt.output = (fs::temp_directory_path() / ("viwid_bench_import_" + std::to_string(::getpid()) +
                                            "_" + run.name + ".viwidrec"))
                  .string();
  tool::Import(opt);
  io::RecordingReader reader;
  if (!reader.Open(opt.output)) throw std::runtime_error(reader.error().message);
  v1::Envelope e;
  while (reader.Next(&e)) run.inputs.push_back(e);
  fs::remove(opt.output);
  run.aps = tool::ReadApCsv(dir + "/aps.csv");
  return run;
}

BenchRun SimulateOfficeRun(const std::string& odometry, uint64_t seed, double duration_s) {
  const sim::OdometryKind kind =
      odometry == "wheel" ? sim::OdometryKind::kWheelLike : sim::OdometryKind::kVioLike;
  const sim::SimulatedRun s = sim::Simulate(sim::OfficeScenario(kind, duration_s, seed));
  BenchRun run;
  run.source = "simulator";
  run.name = "sim_office_" + odometry + "_s" + std::to_string(seed);
  run.inputs = tool::BearingModeEnvelopes(s);
  for (const sim::TruthPose& p : s.truth) run.groundtruth.push_back({p.t_ns, p.world_T_body});
  for (const sim::OdometrySample& o : s.odometry) run.odometry.push_back({o.t_ns, o.odom_T_body});
  for (const sim::SimulatedAp& a : s.aps) run.aps.push_back({a.id, a.position});
  // The array's mounting, as a user would configure it (yaw-pitch-roll).
  v1::ArrayConfig* array = run.base_config.mutable_array();
  const Eigen::Vector3d t = s.body_T_array.translation();
  const Eigen::Vector3d ypr = s.body_T_array.linear().eulerAngles(2, 1, 0);
  array->set_mount_x_m(t.x());
  array->set_mount_y_m(t.y());
  array->set_mount_z_m(t.z());
  array->set_mount_yaw_rad(ypr[0]);
  array->set_mount_pitch_rad(ypr[1]);
  array->set_mount_roll_rad(ypr[2]);
  return run;
}

void WriteRecording(const BenchRun& run, const std::string& path) {
  io::RecordingWriter w;
  v1::RecordingHeader header;
  header.set_producer("viwid_bench_validation");
  header.set_description(run.name);
  std::string error;
  if (!w.Open(path, header, &error)) throw std::runtime_error(error);
  for (const v1::Envelope& e : run.inputs) {
    if (!w.Append(e, &error)) throw std::runtime_error(error);
  }
  if (!w.Close(&error)) throw std::runtime_error(error);
}

int InjectBiasedStretch(BenchRun* run, const testing::BiasedStretch& stretch) {
  if (run->odometry.empty()) return 0;
  const int64_t t0 = run->odometry.front().t_ns;
  int n = 0;
  for (v1::Envelope& e : run->inputs) {
    if (!e.has_bearing()) continue;
    v1::Bearing* br = e.mutable_bearing();
    double azimuth = br->azimuth_rad(), rssi = br->rssi_dbm();
    if (!stretch.Apply(br->ap_mac(), br->timestamp_ns(), t0, &azimuth, &rssi)) continue;
    br->set_azimuth_rad(azimuth);
    br->set_rssi_dbm(rssi);
    ++n;
  }
  return n;
}

int OdometryTruthUntil(BenchRun* run, double until_s) {
  if (run->odometry.empty()) return 0;
  std::map<int64_t, Eigen::Isometry3d> truth;
  for (const tool::StampedPose& p : run->groundtruth) truth.emplace(p.t_ns, p.pose);
  const int64_t until_ns = run->odometry.front().t_ns + static_cast<int64_t>(until_s * 1e9);
  // truth <- odometry at the last replaced sample: carries the later drift on.
  Eigen::Isometry3d truth_T_odom = Eigen::Isometry3d::Identity();
  int replaced = 0;
  auto corrected = [&](int64_t t_ns, const Eigen::Isometry3d& odom_T_body) {
    if (t_ns > until_ns) return Eigen::Isometry3d(truth_T_odom * odom_T_body);
    const auto it = truth.find(t_ns);
    if (it == truth.end())
      throw std::runtime_error(run->name +
                               ": --odometry-truth-until needs the truth at every odometry time");
    truth_T_odom = it->second * odom_T_body.inverse();
    return it->second;
  };
  for (tool::StampedPose& p : run->odometry) {
    replaced += p.t_ns <= until_ns;
    p.pose = corrected(p.t_ns, p.pose);
  }
  truth_T_odom = Eigen::Isometry3d::Identity();
  for (v1::Envelope& e : run->inputs) {
    if (!e.has_odometry()) continue;
    v1::Odometry* o = e.mutable_odometry();
    tool::ToProto(corrected(o->timestamp_ns(), tool::FromProto(o->pose())), o->mutable_pose());
  }
  return replaced;
}

BenchRun StartRunAt(const BenchRun& run, double start_s) {
  if (run.odometry.empty()) throw std::runtime_error(run.name + ": no odometry to start from");
  const int64_t start_ns = run.odometry.front().t_ns + static_cast<int64_t>(start_s * 1e9);
  BenchRun out = run;
  out.name = run.name + "@" + std::to_string(static_cast<int>(std::lround(start_s)));
  if (start_s == 0.0) return out;  // the run itself, to the bit
  auto drop_before = [start_ns](tool::Trajectory* tr) {
    tr->erase(tr->begin(), std::find_if(tr->begin(), tr->end(), [&](const tool::StampedPose& p) {
                return p.t_ns >= start_ns;
              }));
  };
  drop_before(&out.groundtruth);
  drop_before(&out.odometry);
  if (out.odometry.empty() || out.groundtruth.empty())
    throw std::runtime_error(out.name + ": nothing left after the start");
  const auto truth0 =
      std::find_if(out.groundtruth.begin(), out.groundtruth.end(),
                   [&](const tool::StampedPose& p) { return p.t_ns == out.odometry.front().t_ns; });
  if (truth0 == out.groundtruth.end())
    throw std::runtime_error(out.name + ": --starts needs the truth at the first odometry time");
  // world <- odometry frame, such that the first kept odometry pose is the truth.
  const Eigen::Isometry3d world_T_odom = truth0->pose * out.odometry.front().pose.inverse();
  for (tool::StampedPose& p : out.odometry) p.pose = world_T_odom * p.pose;
  out.inputs.clear();
  bool first_odometry = true;
  for (const v1::Envelope& e : run.inputs) {
    if (tool::EnvelopeTime(e) < start_ns) continue;
    out.inputs.push_back(e);
    if (e.has_odometry()) {
      v1::Odometry* o = out.inputs.back().mutable_odometry();
      tool::ToProto(world_T_odom * tool::FromProto(o->pose()), o->mutable_pose());
      if (first_odometry) o->clear_increment_covariance();  // its predecessor is gone
      first_odometry = false;
    }
  }
  return out;
}

}  // namespace viwid::est::bench
