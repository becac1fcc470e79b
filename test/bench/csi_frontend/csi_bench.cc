// Throughput of the CSI frontend on one core, packets per second, for 4x234
// (80 MHz) and 4x52 (20 MHz) CSI from the channel simulator (multipath,
// 20 dB SNR):
//   (a) Covariance      per-packet work only: checks + R_i = X X^H + window update
//   (b) PcabPerPacket   (a) + eigen-solve + azimuth search for every packet
//   (c) Fft2dPerPacket  2D-FFT bearing for every packet (window of 1 packet)
//   (d) MusicPerPacket  (a) + MUSIC for every packet
//   Fft2dAllDelaysPerPacket: (c) over every delay bin (no +-400 ns limit)
//   ChannelSimPacket: one simulated packet (for the scenario simulator's budget)
// Run: csi_bench --benchmark_repetitions=5 --benchmark_format=json
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "viwid/csi/frontend.h"
#include "viwid/csi/packet_check.h"
#include "viwid/sim/channel_sim.h"

namespace {

using namespace viwid;

csi::Bandwidth BandwidthFor(int n) {
  return n == 52 ? csi::Bandwidth::k20MHz : n == 108 ? csi::Bandwidth::k40MHz : csi::Bandwidth::k80MHz;
}

// A pool of distinct packets (different multipath and noise), reused.
std::vector<csi::CsiPacket> Pool(int n) {
  std::mt19937_64 rng(7);
  sim::RadioConfig radio;
  radio.bandwidth = BandwidthFor(n);
  radio.channel = radio.bandwidth == csi::Bandwidth::k20MHz ? 36 : 42;
  const sim::ChannelSimulator simulator(radio, sim::Impairments{});
  const csi::ArrayGeometry array = csi::ArrayGeometry::Square19mm();
  std::vector<csi::CsiPacket> pool;
  for (int i = 0; i < 64; ++i) {
    const sim::PathSet paths = sim::RandomMultipath(0.1 * i, sim::MultipathOptions{}, rng);
    pool.push_back(simulator.Packet(array, paths, 20.0, 0, rng));
  }
  return pool;
}

void Run(benchmark::State& state, csi::FrontendOptions o) {
  const int n = static_cast<int>(state.range(0));
  std::vector<csi::CsiPacket> pool = Pool(n);
  o.min_rssi_dbm = -200.0;
  csi::Frontend f(o, csi::ArrayGeometry::Square19mm());
  int64_t t = 0;
  size_t i = 0, bearings = 0;
  for (auto _ : state) {
    csi::CsiPacket& p = pool[i++ % pool.size()];
    t += 10'000'000;  // 100 packets/s
    p.t_ns = t;
    const csi::AddResult r = f.AddPacket(p);
    bearings += r.bearing ? 1 : 0;
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["bearings_per_packet"] =
      static_cast<double>(bearings) / static_cast<double>(std::max<int64_t>(1, state.iterations()));
}

void BM_Covariance(benchmark::State& state) {
  csi::FrontendOptions o;
  o.emit_rate_hz = 1e-9;  // one bearing at the start, then none: per-packet work only
  Run(state, o);
}

// A bearing for every packet with `algorithm`; window_packets = 0 keeps
// the default window.
csi::FrontendOptions PerPacket(csi::Algorithm algorithm, int window_packets = 0) {
  csi::FrontendOptions o;
  o.algorithm = algorithm;
  o.emit_rate_hz = 0.0;
  o.min_window_packets = 1;
  if (window_packets > 0) o.max_window_packets = window_packets;
  return o;
}

void BM_PcabPerPacket(benchmark::State& state) { Run(state, PerPacket(csi::Algorithm::kPcab)); }

// One packet per 2D-FFT bearing (its cheapest case).
void BM_Fft2dPerPacket(benchmark::State& state) { Run(state, PerPacket(csi::Algorithm::kFft2d, 1)); }

// The same over every delay bin (fft2d_max_delay_s = 0: no +-400 ns limit),
// i.e. the textbook full 2D transform.
void BM_Fft2dAllDelaysPerPacket(benchmark::State& state) {
  csi::FrontendOptions o = PerPacket(csi::Algorithm::kFft2d, 1);
  o.estimator.fft2d_max_delay_s = 0.0;
  Run(state, o);
}

void BM_MusicPerPacket(benchmark::State& state) { Run(state, PerPacket(csi::Algorithm::kMusic)); }

// R_i alone (no checks, no window), for reference.
void BM_PacketCovarianceOnly(benchmark::State& state) {
  const std::vector<csi::CsiPacket> pool = Pool(static_cast<int>(state.range(0)));
  csi::PacketInfo info;
  csi::CheckPacket(pool[0], 4, &info);
  Eigen::MatrixXcd r;
  size_t i = 0;
  for (auto _ : state) {
    csi::PacketCovariance(pool[i++ % pool.size()], info, nullptr, &r);
    benchmark::DoNotOptimize(r.data());
  }
  state.SetItemsProcessed(state.iterations());
}

// The channel simulator itself: one packet (direct path + 3..6 reflections).
void BM_ChannelSimPacket(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  sim::RadioConfig radio;
  radio.bandwidth = BandwidthFor(n);
  radio.channel = radio.bandwidth == csi::Bandwidth::k20MHz ? 36 : 42;
  const sim::ChannelSimulator simulator(radio, sim::Impairments{});
  const csi::ArrayGeometry array = csi::ArrayGeometry::Square19mm();
  std::mt19937_64 rng(9);
  const sim::PathSet paths = sim::RandomMultipath(0.3, sim::MultipathOptions{}, rng);
  for (auto _ : state) benchmark::DoNotOptimize(simulator.Packet(array, paths, 20.0, 0, rng));
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_Covariance)->Arg(234)->Arg(52);
BENCHMARK(BM_PcabPerPacket)->Arg(234)->Arg(52);
BENCHMARK(BM_Fft2dPerPacket)->Arg(234)->Arg(52);
BENCHMARK(BM_Fft2dAllDelaysPerPacket)->Arg(234)->Arg(52);
BENCHMARK(BM_MusicPerPacket)->Arg(234)->Arg(52);
BENCHMARK(BM_PacketCovarianceOnly)->Arg(234)->Arg(52);
BENCHMARK(BM_ChannelSimPacket)->Arg(234)->Arg(52);

}  // namespace

BENCHMARK_MAIN();
