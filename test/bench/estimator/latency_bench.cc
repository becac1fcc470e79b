// Update latency of the Estimator (Google Benchmark; not run by ctest).
//
// A simulated office run (DESIGN §6 bearing errors) with N APs, every AP
// reporting 20 bearings/s that all pass the RSSI filter, odometry at 100 Hz,
// one thread. The latency of an update is the wall time of the AddOdometry
// call that creates a keyframe (the solve, marginalization and AP logic);
// the other calls are O(1). Reported per (window length, AP count) as
// counters median_ms / p99_ms / max_ms over the updates after the window
// has filled; prior_dim and residual_blocks show that the size is bounded.
//
//   viwid_bench_estimator_latency [--benchmark_filter=...]
#include <algorithm>
#include <vector>

#include <benchmark/benchmark.h>

#include "sim_runner.h"
#include "viwid/sim/scenario.h"

namespace {

namespace sim = viwid::sim;
using viwid::est::Estimator;

sim::SimulatedRun MakeRun(int num_aps, double duration_s) {
  sim::ScenarioConfig c = sim::OfficeScenario(sim::OdometryKind::kVioLike, duration_s, 7);
  c.aps.clear();
  c.num_aps = num_aps;
  c.odometry.rate_hz = 100.0;
  c.bearing.update_rate_min_hz = 20.0;
  c.bearing.update_rate_max_hz = 20.0;
  c.rssi.min_report_dbm = -200.0;  // every update is accepted
  return sim::Simulate(c);
}

void BM_UpdateLatency(benchmark::State& state) {
  const double window_s = static_cast<double>(state.range(0));
  const int num_aps = static_cast<int>(state.range(1));
  const double duration_s = std::max(180.0, 3.0 * window_s + 60.0);
  const sim::SimulatedRun run = MakeRun(num_aps, duration_s);
  std::vector<double> latencies;
  uint32_t prior_dim = 0, residuals = 0;
  for (auto _ : state) {
    viwid::est::EstimatorOptions o = viwid::est::testing::OptionsFor(run);
    o.window_s = window_s;
    Estimator est(o);
    latencies.clear();
    const int64_t t_start = run.odometry.front().t_ns;
    uint64_t solves = 0;
    viwid::est::testing::Feed(run, &est, [&](size_t k, const viwid::est::PoseOutput&, double ms) {
      const viwid::est::EstimatorStats st = est.Stats();
      const bool solved = st.solves != solves;
      solves = st.solves;
      if (solved && 1e-9 * static_cast<double>(run.odometry[k].t_ns - t_start) > window_s + 30.0) {
        latencies.push_back(ms);
        prior_dim = st.prior_dimension;
        residuals = st.num_residual_blocks;
      }
    });
  }
  std::sort(latencies.begin(), latencies.end());
  if (latencies.empty()) return;
  state.counters["median_ms"] = latencies[latencies.size() / 2];
  state.counters["p99_ms"] = latencies[std::min(latencies.size() - 1, latencies.size() * 99 / 100)];
  state.counters["max_ms"] = latencies.back();
  state.counters["updates"] = static_cast<double>(latencies.size());
  state.counters["prior_dim"] = prior_dim;
  state.counters["residual_blocks"] = residuals;
}

BENCHMARK(BM_UpdateLatency)
    ->ArgNames({"window_s", "aps"})
    ->Args({5, 8})
    ->Args({10, 8})
    ->Args({20, 8})
    ->Args({40, 8})
    ->Args({20, 4})
    ->Args({20, 16})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
