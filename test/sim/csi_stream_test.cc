// Raw CSI of a run: streamed in time order with the right dimensions and
// identities, and what the project's own frontend (PCAB) makes of it: close
// to the truth without injected errors, and with the run's error statistics
// when they are injected.
#include "viwid/sim/csi_stream.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "viwid/csi/frontend.h"
#include "viwid/sim/stats.h"

namespace viwid::sim {
namespace {

SimulatedRun ShortRun(ArrayKind array = ArrayKind::kSquare) {
  ScenarioConfig c = OfficeScenario(OdometryKind::kVioLike, 20.0, 3);
  c.SetArray(array);
  return Simulate(c);
}

TEST(CsiStreamTest, PacketsAreOrderedAndWellFormed) {
  const SimulatedRun run = ShortRun();
  CsiStreamOptions o;
  o.packet_rate_hz = 20.0;
  CsiStream stream(run, o);
  csi::CsiPacket p;
  CsiPacketInfo info;
  int64_t last = 0;
  std::map<std::string, int> per_ap;
  while (stream.Next(&p, &info)) {
    ASSERT_GE(p.t_ns, last);
    last = p.t_ns;
    ASSERT_EQ(p.num_rx, 4);
    ASSERT_EQ(p.num_tx, 1);
    ASSERT_EQ(p.subcarriers.size(), 234u);
    ASSERT_EQ(p.h.size(), 234u * 4u);
    ASSERT_EQ(p.transmitter, run.aps[static_cast<size_t>(info.ap_index)].id);
    ASSERT_GE(p.rssi_dbm, o.min_rssi_dbm);
    ASSERT_NEAR(info.snr_db, p.rssi_dbm - o.noise_floor_dbm, 1e-9);
    ASSERT_GE(info.num_paths, 3);  // direct + floor + ceiling at least
    ASSERT_LE(info.num_paths, 1 + 6 + o.max_interior_reflections);
    ++per_ap[p.transmitter];
  }
  // Every scheduled packet is either emitted or below sensitivity: 4 APs ×
  // 20/s × 20 s, up to the timing jitter.
  EXPECT_NEAR(static_cast<double>(stream.packets() + stream.below_sensitivity()), 4 * 20 * 20,
              0.02 * 1600);
  EXPECT_GT(stream.packets(), 800u);
  EXPECT_EQ(per_ap.size(), 4u);
}

// Runs the CSI through PCAB; per emitted bearing the signed error against
// the truth and the run's (injected) bearing error nearest in time, degrees.
struct FrontendResult {
  std::vector<double> abs_err, err, run_err;
};
FrontendResult RunFrontend(const SimulatedRun& run, bool inject) {
  CsiStreamOptions o;
  o.packet_rate_hz = 20.0;
  o.inject_bearing_errors = inject;
  CsiStream stream(run, o);
  csi::Frontend frontend(csi::FrontendOptions{}, stream.array());
  csi::CsiPacket p;
  CsiPacketInfo info;
  std::map<std::string, int> index;
  for (size_t i = 0; i < run.aps.size(); ++i) index[run.aps[i].id] = static_cast<int>(i);
  FrontendResult out;
  constexpr double kDeg = 180.0 / M_PI;
  while (stream.Next(&p, &info)) {
    const csi::AddResult r = frontend.AddPacket(p);
    if (!r.bearing) continue;
    const int ap = index[r.bearing->transmitter];
    const Eigen::Isometry3d world_T_array =
        run.trajectory.PoseAt(r.bearing->t_ns) * run.body_T_array;
    const double truth = AzimuthInArray(world_T_array, run.aps[static_cast<size_t>(ap)].position);
    const double e = WrapAngle(r.bearing->azimuth_rad - truth) * kDeg;
    double run_err = std::nan(""), best = 0.3e9;
    for (const SimulatedBearing& b : run.bearings) {
      const double gap = std::abs(static_cast<double>(b.t_ns - r.bearing->t_ns));
      if (b.ap_index == ap && gap < best) {
        best = gap;
        run_err = b.error_rad * kDeg;
      }
    }
    out.abs_err.push_back(std::abs(e));
    out.err.push_back(e);
    out.run_err.push_back(run_err);
  }
  return out;
}

TEST(CsiStreamTest, FrontendSeesTheGeometryAndTheInjectedErrors) {
  const SimulatedRun run = ShortRun();
  const FrontendResult clean = RunFrontend(run, false);
  const FrontendResult injected = RunFrontend(run, true);
  ASSERT_GT(clean.abs_err.size(), 150u);
  // Multipath alone: PCAB mostly finds the AP.
  EXPECT_LT(Percentile(clean.abs_err, 50), 15.0);
  // With injection, where the run's error is large the frontend follows it:
  // its bearing is nearer truth + injected error than the truth.
  int large = 0, follows = 0;
  for (size_t i = 0; i < injected.err.size(); ++i) {
    const double r = injected.run_err[i];
    if (!std::isfinite(r) || std::abs(r) < 25.0) continue;
    ++large;
    follows += std::abs(WrapAngle((injected.err[i] - r) * M_PI / 180.0)) <
               std::abs(injected.err[i] * M_PI / 180.0);
  }
  ASSERT_GT(large, 20);
  EXPECT_GT(static_cast<double>(follows) / large, 0.6);  // ignoring it: ~0.25
}

TEST(CsiStreamTest, StreamCsiStopsWhenAsked) {
  const SimulatedRun run = ShortRun();
  int seen = 0;
  const uint64_t n =
      StreamCsi(run, CsiStreamOptions{},
                [&](const csi::CsiPacket&, const CsiPacketInfo&) { return ++seen < 10; });
  EXPECT_EQ(n, 10u);
}

TEST(CsiStreamTest, RejectsBadOptions) {
  const SimulatedRun run = ShortRun();
  CsiStreamOptions o;
  o.packet_rate_hz = 0.0;
  EXPECT_THROW(CsiStream(run, o), std::invalid_argument);
  o = CsiStreamOptions{};
  o.channel = 999;
  EXPECT_THROW(CsiStream(run, o), std::invalid_argument);
}

TEST(CsiStreamTest, LinearArrayPackets) {
  const SimulatedRun run = ShortRun(ArrayKind::kLinear);
  CsiStreamOptions o;
  o.linear_num_antennas = 3;
  CsiStream stream(run, o);
  csi::CsiPacket p;
  CsiPacketInfo info;
  ASSERT_TRUE(stream.Next(&p, &info));
  EXPECT_EQ(p.num_rx, 3);
  EXPECT_TRUE(stream.array().front_back_ambiguous());
}

}  // namespace
}  // namespace viwid::sim
