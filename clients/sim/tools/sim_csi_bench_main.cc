// viwid_sim_csi_bench: streams the raw CSI of an office run through the
// project's CSI frontend (PCAB) and prints the generation rate and the
// frontend's bearing errors, with and without injected bearing errors
// (docs/simulator.md §CSI).
//
//   viwid_sim_csi_bench [--duration S] [--rate HZ] [--seed N] [--array square|linear]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <string>
#include <vector>

#include "viwid/csi/frontend.h"
#include "viwid/sim/csi_stream.h"
#include "viwid/sim/stats.h"

namespace {

void Run(const viwid::sim::SimulatedRun& run, double rate, bool inject) {
  viwid::sim::CsiStreamOptions o;
  o.packet_rate_hz = rate;
  o.inject_bearing_errors = inject;
  viwid::sim::CsiStream stream(run, o);
  viwid::csi::Frontend frontend(viwid::csi::FrontendOptions{}, stream.array());
  std::map<std::string, Eigen::Vector3d> ap;
  for (const auto& a : run.aps) ap[a.id] = a.position;
  viwid::csi::CsiPacket p;
  viwid::sim::CsiPacketInfo info;
  std::vector<double> err;
  double gen_s = 0.0;
  const bool linear = run.config.array.kind == viwid::sim::ArrayKind::kLinear;
  for (;;) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool more = stream.Next(&p, &info);
    gen_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!more) break;
    const auto r = frontend.AddPacket(p);
    if (!r.bearing) continue;
    const double truth = viwid::sim::AzimuthInArray(
        run.trajectory.PoseAt(r.bearing->t_ns) * run.body_T_array, ap[r.bearing->transmitter]);
    const double ref = linear ? viwid::sim::FoldFront(truth) : truth;
    const double rep =
        linear ? viwid::sim::FoldFront(r.bearing->azimuth_rad) : r.bearing->azimuth_rad;
    err.push_back(std::abs(viwid::sim::WrapAngle(rep - ref)) * 180.0 / M_PI);
  }
  using viwid::sim::Percentile;
  std::printf(
      "%-9s %8llu packets (%llu below sensitivity), %.0f packets/s generated; PCAB %zu bearings: "
      "|error| median %.1f°, 80th %.1f°, 90th %.1f°, 99th %.1f°\n",
      inject ? "injected" : "multipath", static_cast<unsigned long long>(stream.packets()),
      static_cast<unsigned long long>(stream.below_sensitivity()), stream.packets() / gen_s,
      err.size(), Percentile(err, 50), Percentile(err, 80), Percentile(err, 90),
      Percentile(err, 99));
}

}  // namespace

int main(int argc, char** argv) {
  double duration = 120.0, rate = 100.0;
  uint64_t seed = 1;
  viwid::sim::ArrayKind array = viwid::sim::ArrayKind::kSquare;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--duration")
      duration = std::atof(v.c_str());
    else if (k == "--rate")
      rate = std::atof(v.c_str());
    else if (k == "--seed")
      seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--array")
      array = v == "linear" ? viwid::sim::ArrayKind::kLinear : viwid::sim::ArrayKind::kSquare;
    else {
      std::fprintf(stderr,
                   "usage: viwid_sim_csi_bench [--duration S] [--rate HZ] [--seed N] [--array "
                   "square|linear]\n");
      return 2;
    }
  }
  try {
    viwid::sim::ScenarioConfig c =
        viwid::sim::OfficeScenario(viwid::sim::OdometryKind::kVioLike, duration, seed);
    c.SetArray(array);
    const viwid::sim::SimulatedRun run = viwid::sim::Simulate(c);
    std::printf("office, %s array, %.0f s, %.0f packets/s per AP, seed %llu\n",
                viwid::sim::ToString(array), duration, rate, static_cast<unsigned long long>(seed));
    Run(run, rate, false);
    Run(run, rate, true);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
