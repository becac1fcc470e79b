// Update latency of the Estimator (Google Benchmark; not run by ctest).
//
// A simulated office run (DESIGN §6 bearing errors) with N APs, every AP
// reporting 20 bearings/s that all pass the RSSI filter, odometry at 100 Hz,
// one thread. The latency of an update is the wall time of the AddOdometry
// call that creates a keyframe (the solve, marginalization and AP logic);
// the other calls are O(1). Reported per (window length, AP count) as
// counters median_ms / p99_ms / max_ms over the updates after the window
// has filled; prior_dim and residual_blocks show that the size is bounded.
// cpu_median_ms / cpu_p99_ms: the thread's CPU time over the same updates
// (with the bearings fed since the previous odometry sample, microseconds):
// on the shared, loaded machine the wall time includes waiting for a core,
// the CPU time does not. Third argument: max_iterations (0 = the default),
// so that iteration caps are compared as ratios within one run.
//
//   viwid_bench_estimator_latency [--benchmark_filter=...]
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <vector>

#include "sim_runner.h"
#include "viwid/sim/scenario.h"
#include "viwid/tool/logging.h"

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

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double At(const std::vector<double>& sorted, double p) {
  return sorted[std::min(sorted.size() - 1,
                         static_cast<size_t>(static_cast<double>(sorted.size()) * p))];
}

void BM_UpdateLatency(benchmark::State& state) {
  const double window_s = static_cast<double>(state.range(0));
  const int num_aps = static_cast<int>(state.range(1));
  const int max_iterations = static_cast<int>(state.range(2));
  // 0: the repeated-places inflation of prior bearings off (its cost).
  const bool places = state.range(3) != 0;
  const double duration_s = std::max(180.0, 3.0 * window_s + 60.0);
  const sim::SimulatedRun run = MakeRun(num_aps, duration_s);
  std::vector<double> latencies, cpu;
  uint32_t prior_dim = 0, residuals = 0;
  for (auto _ : state) {
    viwid::est::EstimatorOptions o = viwid::est::testing::OptionsFor(run);
    o.window_s = window_s;
    if (max_iterations > 0) o.max_iterations = static_cast<uint32_t>(max_iterations);
    viwid::est::EstimatorTuning tuning;
    if (!places) tuning.prior_places.radius_m = 0.0;
    Estimator est(o, tuning);
    latencies.clear();
    cpu.clear();
    double cpu_before = ThreadCpuMs();
    const int64_t t_start = run.odometry.front().t_ns;
    uint64_t solves = 0;
    viwid::est::testing::Feed(run, &est, [&](size_t k, const viwid::est::PoseOutput&, double ms) {
      const double cpu_now = ThreadCpuMs();
      const double cpu_ms = cpu_now - cpu_before;
      const viwid::est::EstimatorStats st = est.Stats();
      const bool solved = st.solves != solves;
      solves = st.solves;
      if (solved && 1e-9 * static_cast<double>(run.odometry[k].t_ns - t_start) > window_s + 30.0) {
        latencies.push_back(ms);
        cpu.push_back(cpu_ms);
        prior_dim = st.prior_dimension;
        residuals = st.num_residual_blocks;
      }
      cpu_before = ThreadCpuMs();
    });
  }
  std::sort(latencies.begin(), latencies.end());
  std::sort(cpu.begin(), cpu.end());
  if (latencies.empty()) return;
  state.counters["median_ms"] = At(latencies, 0.5);
  state.counters["p99_ms"] = At(latencies, 0.99);
  state.counters["max_ms"] = latencies.back();
  state.counters["cpu_median_ms"] = At(cpu, 0.5);
  state.counters["cpu_p99_ms"] = At(cpu, 0.99);
  state.counters["updates"] = static_cast<double>(latencies.size());
  state.counters["prior_dim"] = prior_dim;
  state.counters["residual_blocks"] = residuals;
}

BENCHMARK(BM_UpdateLatency)
    ->ArgNames({"window_s", "aps", "iters", "places"})
    ->Args({5, 8, 0, 1})
    ->Args({10, 8, 0, 1})
    ->Args({20, 8, 0, 1})
    ->Args({20, 8, 0, 0})
    ->Args({40, 8, 0, 1})
    ->Args({20, 4, 0, 1})
    ->Args({20, 16, 0, 1})
    ->Args({20, 8, 3, 1})
    ->Args({20, 8, 5, 1})
    ->Args({20, 8, 10, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

// BENCHMARK_MAIN, after the tools' glog set-up (Ceres' warnings counted,
// not interleaved with the table).
int main(int argc, char** argv) {
  viwid::tool::InitToolLogging(argv[0]);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
