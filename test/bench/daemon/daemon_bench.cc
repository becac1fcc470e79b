// viwidd benchmark (not a test): replays 100 Hz odometry + 4 APs x 100 raw
// CSI packets/s (80 MHz, 4 antennas) of a simulated office run through a real
// viwidd over ipc sockets and reports
//   - CPU seconds per hour of data (and % of one core at real time),
//   - peak RSS, and RSS growth per hour after warm-up (least-squares slope),
//   - pose latency, sensor message sent -> pose received: median, p99, max.
// Targets (DESIGN §7, issue 5): <= 5% of one core, peak RSS <= 64 MB,
// growth <= 1 MB/h, latency p99 <= 20 ms.
//
//   daemon_bench [--duration_s 600] [--speed 1] [--bandwidth 80] [--seed 1]
//                [--warmup_fraction 0.25] [--json FILE] [--config 'TEXT']
// --config appends DaemonConfig text (e.g. 'publish { map_interval_s: 30 }').
// --speed > 1 replays faster than real time (CPU per hour of data stays
// comparable; latency is then measured under that higher load).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_measure.h"
#include "daemon_harness.h"
#include "sim_feed.h"

using namespace viwid;
using namespace viwid::daemon::testing;
using namespace viwid::daemon::bench;

namespace {

struct Args {
  double duration_s = 600;
  double speed = 1.0;
  int bandwidth = 80;
  uint64_t seed = 1;
  double warmup_fraction = 0.25;
  std::string json;
  std::string config;  // extra DaemonConfig text appended to the matching array config
};

bool Parse(int argc, char** argv, Args* a) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (i + 1 >= argc) return false;
    const std::string v = argv[++i];
    if (k == "--duration_s") a->duration_s = std::stod(v);
    else if (k == "--speed") a->speed = std::stod(v);
    else if (k == "--bandwidth") a->bandwidth = std::stoi(v);
    else if (k == "--seed") a->seed = std::stoull(v);
    else if (k == "--warmup_fraction") a->warmup_fraction = std::stod(v);
    else if (k == "--json") a->json = v;
    else if (k == "--config") a->config = v;
    else return false;
  }
  return a->duration_s > 0 && a->speed > 0 && (a->bandwidth == 20 || a->bandwidth == 80);
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!Parse(argc, argv, &args)) {
    std::cerr << "usage: daemon_bench [--duration_s S] [--speed X] [--bandwidth 20|80] "
                 "[--seed N] [--warmup_fraction F] [--json FILE] [--config TEXT]\n";
    return 2;
  }
  sim::ScenarioConfig sc = sim::OfficeScenario(sim::OdometryKind::kVioLike, args.duration_s,
                                               args.seed);
  sc.odometry.rate_hz = 100.0;
  std::cerr << "simulating " << args.duration_s << " s of office data..." << std::endl;
  const sim::SimulatedRun run = sim::Simulate(sc);
  CsiSynthesizer csi(run, args.bandwidth, 25.0, args.seed);

  DaemonProcess d;
  std::string error;
  const std::unique_ptr<Subscriber> subscriber =
      StartSubscribed(&d, MatchingConfigText(run) + args.config, {"pose"}, &error);
  if (!subscriber) {
    std::cerr << error << std::endl;
    return 1;
  }
  Subscriber& sub = *subscriber;

  // Send times by odometry timestamp; the receiver thread matches poses.
  std::mutex mu;
  std::map<int64_t, std::chrono::steady_clock::time_point> sent;
  std::vector<double> latency_ms;
  std::atomic<bool> stop{false};
  std::atomic<size_t> poses{0};
  std::thread receiver([&] {
    while (!stop) {
      auto m = sub.Receive(std::chrono::milliseconds(50));
      if (!m || m->first != "pose") continue;
      const auto now = std::chrono::steady_clock::now();
      v1::PoseEstimate p;
      if (!p.ParseFromString(m->second)) continue;
      std::lock_guard<std::mutex> lock(mu);
      auto it = sent.find(p.timestamp_ns());
      if (it != sent.end()) {
        latency_ms.push_back(std::chrono::duration<double, std::milli>(now - it->second).count());
        sent.erase(it);
      }
      ++poses;
    }
  });

  struct Sample {
    double data_s, cpu_s, rss;
  };
  std::vector<Sample> samples;
  Producer producer(d.context(), d.input_endpoint());
  const int64_t t0 = run.odometry.front().t_ns;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds(d.pid());
  auto next_sample = wall0;
  size_t csi_sent = 0;
  const size_t n_aps = run.aps.size();
  for (size_t i = 0; i < run.odometry.size(); ++i) {
    const int64_t t = run.odometry[i].t_ns;
    const auto due = wall0 + std::chrono::nanoseconds(
                                 static_cast<int64_t>(static_cast<double>(t - t0) / args.speed));
    std::this_thread::sleep_until(due);
    // CSI first (each AP 100 packets/s, phases spread over the 10 ms tick),
    // then the odometry whose pose latency is measured.
    for (size_t a = 0; a < n_aps; ++a) {
      const int64_t tc = t - 10'000'000 + static_cast<int64_t>(10'000'000 * (a + 1) / (n_aps + 1));
      if (tc > t0) {
        producer.Send(csi.Packet(a, tc));
        ++csi_sent;
      }
    }
    {
      std::lock_guard<std::mutex> lock(mu);
      sent[t] = std::chrono::steady_clock::now();
    }
    producer.Send(OdometryEnvelope(run.odometry[i]));
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_sample) {
      double rss = 0, hwm = 0;
      Memory(d.pid(), &rss, &hwm);
      samples.push_back({static_cast<double>(t - t0) * 1e-9, CpuSeconds(d.pid()) - cpu0, rss});
      next_sample = now + std::chrono::milliseconds(500);
    }
  }
  const auto wall_end = std::chrono::steady_clock::now();
  const auto tail = wall_end + std::chrono::seconds(5);
  while (poses < run.odometry.size() && std::chrono::steady_clock::now() < tail) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double cpu_total = CpuSeconds(d.pid()) - cpu0;
  double rss = 0, hwm = 0;
  Memory(d.pid(), &rss, &hwm);
  stop = true;
  receiver.join();
  auto status = d.Status();
  if (!status) {
    std::cerr << "viwidd is not answering (crashed?); its log:\n" << d.Log() << std::endl;
  }
  d.Terminate(std::chrono::seconds(3));

  const double data_s = static_cast<double>(run.odometry.back().t_ns - t0) * 1e-9;
  const double wall_s = std::chrono::duration<double>(wall_end - wall0).count();
  // RSS growth: least-squares slope over data time after the warm-up.
  std::vector<std::pair<double, double>> after_warmup;
  for (const auto& s : samples) {
    if (s.data_s >= args.warmup_fraction * data_s) after_warmup.emplace_back(s.data_s, s.rss);
  }
  const double slope = Slope(after_warmup);  // bytes / s
  const double growth_mb_h = slope * 3600.0 / 1e6;
  const double cpu_per_hour = cpu_total / data_s * 3600.0;
  const double core_pct = cpu_total / data_s * 100.0;

  std::ostringstream json;
  json.precision(6);
  json << "{\"data_s\": " << data_s << ", \"wall_s\": " << wall_s << ", \"speed\": " << args.speed
       << ", \"bandwidth_mhz\": " << args.bandwidth << ", \"odometry_sent\": "
       << run.odometry.size() << ", \"csi_sent\": " << csi_sent << ", \"poses_received\": "
       << poses.load() << ", \"cpu_s\": " << cpu_total << ", \"cpu_s_per_data_hour\": "
       << cpu_per_hour << ", \"core_percent_at_real_time\": " << core_pct
       << ", \"peak_rss_mb\": " << hwm / 1e6 << ", \"final_rss_mb\": " << rss / 1e6
       << ", \"rss_growth_mb_per_hour\": " << growth_mb_h
       << ", \"latency_ms_median\": " << Percentile(latency_ms, 0.5)
       << ", \"latency_ms_p90\": " << Percentile(latency_ms, 0.90)
       << ", \"latency_ms_p99\": " << Percentile(latency_ms, 0.99)
       << ", \"latency_ms_p999\": " << Percentile(latency_ms, 0.999)
       << ", \"latency_over_20ms_fraction\": "
       << static_cast<double>(std::count_if(latency_ms.begin(), latency_ms.end(),
                                            [](double v) { return v > 20.0; })) /
              std::max<size_t>(1, latency_ms.size())
       << ", \"latency_ms_max\": " << Percentile(latency_ms, 1.0);
  if (status) {
    json << ", \"solves\": " << status->solve().count() << ", \"solve_ms_median\": "
         << status->solve().median_ms() << ", \"solve_ms_p99\": " << status->solve().p99_ms()
         << ", \"num_aps\": " << status->num_aps() << ", \"bearings_emitted\": "
         << status->bearings_emitted();
    uint64_t dropped = 0;
    for (const auto& [k, v] : status->dropped()) dropped += v;
    json << ", \"dropped\": " << dropped;
    json << ", \"map_snapshot_us_max\": "
         << MapValue(status->counters(), "estimator/map_snapshot_us_max")
         << ", \"heap_in_use_mb\": "
         << MapValue(status->counters(), "process/heap_in_use_bytes") / 1e6
         << ", \"heap_held_mb\": " << MapValue(status->counters(), "process/heap_held_bytes") / 1e6;
  }
  json << ", \"load_average_1min\": " << LoadAverage() << "}";
  std::cout << json.str() << std::endl;
  if (!args.json.empty()) std::ofstream(args.json) << json.str() << "\n";
  // The RSS timeline, ten points, for eyeballing warm-up and growth.
  std::cerr << "RSS (data s: MB):";
  for (size_t i = 0; i < samples.size(); i += std::max<size_t>(1, samples.size() / 10)) {
    std::cerr << " " << static_cast<int>(samples[i].data_s) << ": " << samples[i].rss / 1e6;
  }
  std::cerr << std::endl;
  std::cerr << "CPU " << cpu_per_hour << " s per hour of data (" << core_pct
            << "% of one core at real time); peak RSS " << hwm / 1e6 << " MB, growth "
            << growth_mb_h << " MB/h after warm-up; pose latency median "
            << Percentile(latency_ms, 0.5) << " ms, p99 " << Percentile(latency_ms, 0.99)
            << " ms" << std::endl;
  return 0;
}
