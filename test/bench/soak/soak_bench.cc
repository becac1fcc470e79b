// viwid_soak: the long-run check of issue 8 (a benchmark-style tool, not a
// test; ctest never runs it). Three hours (by default) of the simulated office
// with revisits (LongOfficeScenario: VIO-like odometry, 4 APs) are replayed as
// fast as a real viwidd takes them, over ipc sockets, and the tool reports
//   - the daemon's RSS (and heap in use, from status) over sensor time, and
//     its growth per hour after the warm-up (least-squares slope, MB/h);
//   - per slice of sensor time (10 min): pose latency inside the daemon
//     (receive -> publish, PoseEstimate.latency_ns) median/p99, the solve
//     duration median/p99 (status, last 1000 solves at the slice's end), the
//     daemon's CPU seconds and the wall time the slice took;
//   - per slice: XY error of the published poses against the ground truth,
//     median/p90, beside odometry alone;
//   - the verdict against the targets: growth <= 1 MB/h after warm-up, no
//     slice slower (solve median, daemon CPU) or less accurate (viwid's XY
//     median, p90) than the first by more than 20%, and (DESIGN §7) the last
//     hour no worse than the first;
//   - for diagnosis per slice: the error after the best SE(2) fit and that
//     fit's rotation and shift (a drifted map frame vs a locally worse
//     estimate), and the daemon's AP map against the true APs.
//
// Input: odometry plus either raw CSI (--input csi, the default: 20 MHz,
// --csi_rate packets/s per AP, image-source multipath) synthesized on the fly
// and turned into bearings by the daemon's own frontend (3 h x 4 APs x 20/s =
// 864k packets, ~3 min of synthesis), or ready-made bearings (--input
// bearings: the simulator's DESIGN §6 error model at ~11-14 Hz per AP, about
// the frontend's 10 Hz), which leave the frontend out.
// Nothing is held in memory but the simulated run: envelopes are made as they
// are sent.
//
// Replay: at most --max_outstanding odometry messages ahead of the poses
// received (1 = lock-step), so nothing is dropped and the pose latency is the
// daemon's service time, not a queue the replay itself built up.
//
//   viwid_soak [--duration_s 10800] [--slice_s 600] [--warmup_s 1800]
//              [--sample_s 60] [--input csi|bearings] [--csi_rate 20]
//              [--odometry vio|wheel] [--odometry_rate_hz 20] [--seed 1]
//              [--max_outstanding 1] [--json FILE] [--config TEXT]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench_measure.h"
#include "daemon_harness.h"
#include "envelope_stream.h"
#include "se2_alignment.h"
#include "sim_feed.h"
#include "viwid/daemon/translate.h"

using namespace viwid;
using namespace viwid::daemon::testing;
using namespace viwid::daemon::bench;

namespace {

struct Args {
  double duration_s = 3 * 3600.0;
  double slice_s = 600;
  double warmup_s = 1800;
  double sample_s = 60;
  bool csi = true;
  double csi_rate = 20;
  sim::OdometryKind odometry = sim::OdometryKind::kVioLike;
  double odometry_rate_hz = 20;
  uint64_t seed = 1;
  size_t max_outstanding = 1;
  double tolerance = 0.20;  // "no slice worse than the first by more than 20%"
  double growth_limit_mb_h = 1.0;
  std::string json;
  std::string config;
};

bool Parse(int argc, char** argv, Args* a) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (i + 1 >= argc) return false;
    const std::string v = argv[++i];
    if (k == "--duration_s")
      a->duration_s = std::stod(v);
    else if (k == "--slice_s")
      a->slice_s = std::stod(v);
    else if (k == "--warmup_s")
      a->warmup_s = std::stod(v);
    else if (k == "--sample_s")
      a->sample_s = std::stod(v);
    else if (k == "--input" && (v == "bearings" || v == "csi"))
      a->csi = v == "csi";
    else if (k == "--csi_rate")
      a->csi_rate = std::stod(v);
    else if (k == "--odometry" && (v == "vio" || v == "wheel"))
      a->odometry = v == "vio" ? sim::OdometryKind::kVioLike : sim::OdometryKind::kWheelLike;
    else if (k == "--odometry_rate_hz")
      a->odometry_rate_hz = std::stod(v);
    else if (k == "--seed")
      a->seed = std::stoull(v);
    else if (k == "--max_outstanding")
      a->max_outstanding = std::stoul(v);
    else if (k == "--json")
      a->json = v;
    else if (k == "--config")
      a->config = v;
    else
      return false;
  }
  return a->duration_s > 0 && a->slice_s > 0 && a->sample_s > 0 && a->warmup_s >= 0 &&
         a->csi_rate > 0 && a->odometry_rate_hz > 0 && a->max_outstanding > 0 &&
         a->duration_s >= a->slice_s;
}

struct Sample {
  double data_s = 0, wall_s = 0, cpu_s = 0, rss_mb = 0, heap_in_use_mb = 0;
};

struct Slice {
  std::vector<double> viwid_err, odometry_err, latency_ms;
  std::vector<Eigen::Vector2d> estimate_xy, truth_xy;  // for the SE(2) alignment
  double wall_s = 0, cpu_s = 0, load = NAN;
  double solve_median_ms = NAN, solve_p99_ms = NAN;
  uint64_t solves = 0;  // in this slice
  double rss_mb_end = 0;
  uint32_t num_aps = 0;
  double ap_err_median_m = NAN, ap_err_max_m = NAN;  // XY, the daemon's map vs the truth
};

double Median(const std::vector<double>& v) { return Percentile(v, 0.5); }

// "value is no more than (1 + tol) times the baseline".
bool Within(double value, double baseline, double tol) {
  return std::isfinite(value) && std::isfinite(baseline) && value <= baseline * (1.0 + tol);
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!Parse(argc, argv, &args)) {
    std::cerr << "usage: viwid_soak [--duration_s S] [--slice_s S] [--warmup_s S] [--sample_s S] "
                 "[--input csi|bearings] [--csi_rate N] [--odometry vio|wheel] "
                 "[--odometry_rate_hz HZ] [--seed N] [--max_outstanding N] [--json FILE] "
                 "[--config TEXT]\n";
    return 2;
  }
  sim::ScenarioConfig sc = sim::OfficeScenario(args.odometry, args.duration_s, args.seed);
  sc.odometry.rate_hz = args.odometry_rate_hz;
  std::cerr << "simulating " << args.duration_s << " s of office data..." << std::endl;
  const sim::SimulatedRun run = sim::Simulate(sc);
  const int64_t t0 = run.odometry.front().t_ns;
  const size_t num_slices = static_cast<size_t>(
      std::ceil(static_cast<double>(run.odometry.back().t_ns - t0) * 1e-9 / args.slice_s - 1e-9));

  DaemonProcess d;
  std::string error;
  const std::unique_ptr<Subscriber> subscriber =
      StartSubscribed(&d, MatchingConfigText(run) + args.config, {"pose"}, &error);
  if (!subscriber) {
    std::cerr << error << std::endl;
    return 1;
  }
  Subscriber& sub = *subscriber;
  Producer producer(d.context(), d.input_endpoint());

  std::vector<Slice> slices(std::max<size_t>(1, num_slices));
  std::vector<Sample> samples;
  size_t odometry_sent = 0, poses = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds(d.pid());
  auto wall_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  };
  auto slice_of = [&](int64_t t) {
    return std::min(slices.size() - 1,
                    static_cast<size_t>(static_cast<double>(t - t0) * 1e-9 / args.slice_s));
  };
  // Scores one pose against the truth and odometry at its timestamp.
  auto take = [&](std::chrono::milliseconds wait) {
    auto m = sub.Receive(wait);
    if (!m) return false;
    if (m->first != "pose") return true;
    v1::PoseEstimate p;
    if (!p.ParseFromString(m->second)) return true;
    ++poses;
    const auto it = std::lower_bound(run.truth.begin(), run.truth.end(), p.timestamp_ns(),
                                     [](const sim::TruthPose& a, int64_t t) { return a.t_ns < t; });
    if (it == run.truth.end() || it->t_ns != p.timestamp_ns()) return true;
    const size_t k = static_cast<size_t>(it - run.truth.begin());
    Slice& s = slices[slice_of(p.timestamp_ns())];
    const Eigen::Vector3d truth = it->world_T_body.translation();
    const Eigen::Vector3d estimate = daemon::ToIsometry(p.pose()).translation();
    s.viwid_err.push_back((estimate - truth).head<2>().norm());
    s.estimate_xy.push_back(estimate.head<2>());
    s.truth_xy.push_back(truth.head<2>());
    s.odometry_err.push_back((run.odometry[k].odom_T_body.translation() - truth).head<2>().norm());
    s.latency_ms.push_back(static_cast<double>(p.latency_ns()) * 1e-6);
    return true;
  };
  // Waits until every odometry sent has its pose (bounded), then samples.
  auto drain = [&] {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (poses < odometry_sent && std::chrono::steady_clock::now() < deadline) {
      take(std::chrono::milliseconds(50));
    }
  };
  std::optional<v1::Status> status;
  auto sample = [&](double data_s) {
    Sample s;
    s.data_s = data_s;
    s.wall_s = wall_s();
    s.cpu_s = CpuSeconds(d.pid()) - cpu0;
    double rss = 0, hwm = 0;
    Memory(d.pid(), &rss, &hwm);
    s.rss_mb = rss / 1e6;
    status = d.Status();
    if (status) s.heap_in_use_mb = MapValue(status->counters(), "process/heap_in_use_bytes") / 1e6;
    samples.push_back(s);
  };

  sample(0);
  double next_sample_s = args.sample_s;
  size_t current_slice = 0;
  double slice_start_wall = 0, slice_start_cpu = 0;
  uint64_t solves_before = 0;
  auto close_slice = [&](size_t i) {
    Slice& s = slices[i];
    const Sample& last = samples.back();
    s.wall_s = last.wall_s - slice_start_wall;
    s.cpu_s = last.cpu_s - slice_start_cpu;
    s.rss_mb_end = last.rss_mb;
    s.load = LoadAverage();
    if (status) {
      s.solve_median_ms = status->solve().median_ms();
      s.solve_p99_ms = status->solve().p99_ms();
      s.solves = status->solve().count() - solves_before;
      solves_before = status->solve().count();
      s.num_aps = status->num_aps();
    }
    v1::Request req;
    req.mutable_get_map();
    if (auto reply = d.Request(req); reply && reply->has_map()) {
      std::vector<double> err;
      for (const auto& ap : reply->map().aps()) {
        for (const auto& truth : run.aps) {
          if (truth.id != ap.ap_mac()) continue;
          err.push_back(std::hypot(ap.position().x() - truth.position.x(),
                                   ap.position().y() - truth.position.y()));
        }
      }
      s.ap_err_median_m = Median(err);
      s.ap_err_max_m = Percentile(err, 1.0);
    }
    slice_start_wall = last.wall_s;
    slice_start_cpu = last.cpu_s;
    std::cerr << "slice " << i << " done: wall " << s.wall_s << " s, viwid median "
              << Median(s.viwid_err) << " m, RSS " << s.rss_mb_end << " MB" << std::endl;
  };

  EnvelopeStream stream(run, args.csi, args.csi_rate, args.seed);
  v1::Envelope e;
  size_t odometry_index = 0;
  bool ok = true;
  while (stream.Next(&e, &odometry_index)) {
    if (odometry_index != SIZE_MAX) {
      const double data_s = static_cast<double>(run.odometry[odometry_index].t_ns - t0) * 1e-9;
      // Sample (and close a slice) at boundaries of sensor time, once
      // everything before the boundary has been processed and published.
      if (data_s >= next_sample_s) {
        drain();
        sample(next_sample_s);
        next_sample_s += args.sample_s;
        const size_t slice = slice_of(run.odometry[odometry_index].t_ns);
        if (slice != current_slice) {
          close_slice(current_slice);
          current_slice = slice;
        }
      }
    }
    if (!producer.Send(e)) {
      std::cerr << "send failed" << std::endl;
      ok = false;
      break;
    }
    if (odometry_index == SIZE_MAX) continue;
    ++odometry_sent;
    while (take(std::chrono::milliseconds(0))) {
    }
    const auto stall = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (odometry_sent > poses + args.max_outstanding) {
      if (std::chrono::steady_clock::now() > stall) {
        std::cerr << "the daemon stopped publishing poses" << std::endl;
        ok = false;
        break;
      }
      take(std::chrono::milliseconds(50));
    }
    if (!ok) break;
  }
  drain();
  const double end_s = static_cast<double>(run.odometry.back().t_ns - t0) * 1e-9;
  if (end_s > samples.back().data_s) sample(end_s);
  close_slice(current_slice);
  double rss = 0, hwm = 0;
  Memory(d.pid(), &rss, &hwm);
  status = d.Status();
  if (!status)
    std::cerr << "viwidd is not answering (crashed?); its log:\n" << d.Log() << std::endl;
  uint64_t dropped = 0, rejected = 0;
  std::string reasons;  // "reason: count, ..." of the rejections and drops
  if (status) {
    for (const auto& [k, v] : status->dropped()) {
      dropped += v;
      reasons += (reasons.empty() ? "" : ", ") + ("dropped " + k) + ": " + std::to_string(v);
    }
    for (const auto& [k, v] : status->rejected()) {
      rejected += v;
      reasons += (reasons.empty() ? "" : ", ") + k + ": " + std::to_string(v);
    }
  }
  d.Terminate(std::chrono::seconds(3));

  // Growth after the warm-up: RSS and heap in use against sensor hours.
  std::vector<std::pair<double, double>> rss_xy, heap_xy;
  for (const Sample& s : samples) {
    if (s.data_s < args.warmup_s) continue;
    rss_xy.emplace_back(s.data_s / 3600.0, s.rss_mb);
    heap_xy.emplace_back(s.data_s / 3600.0, s.heap_in_use_mb);
  }
  const double rss_growth = Slope(rss_xy), heap_growth = Slope(heap_xy);

  // Verdict per slice against the first.
  const Slice& first = slices.front();
  const double tol = args.tolerance;
  std::vector<std::string> slower, slower_tail, less_accurate;
  for (size_t i = 1; i < slices.size(); ++i) {
    const Slice& s = slices[i];
    // Judged on the daemon's CPU time and the solve median: both measure
    // the work the daemon does. Tails (p99) are printed beside them but not
    // judged: on a shared machine they mostly measure waiting for a core
    // (the load average is in the table).
    if (!Within(s.solve_median_ms, first.solve_median_ms, tol) ||
        !Within(s.cpu_s, first.cpu_s, tol)) {
      slower.push_back(std::to_string(i));
    }
    if (!Within(Percentile(s.latency_ms, 0.99), Percentile(first.latency_ms, 0.99), tol) ||
        !Within(s.solve_p99_ms, first.solve_p99_ms, tol)) {
      slower_tail.push_back(std::to_string(i));
    }
    if (!Within(Median(s.viwid_err), Median(first.viwid_err), tol) ||
        !Within(Percentile(s.viwid_err, 0.9), Percentile(first.viwid_err, 0.9), tol)) {
      less_accurate.push_back(std::to_string(i));
    }
  }
  // DESIGN §7: the last hour no worse than the first (when there are two).
  std::vector<double> first_hour, last_hour;
  const size_t per_hour = static_cast<size_t>(std::lround(3600.0 / args.slice_s));
  if (per_hour > 0 && slices.size() >= 2 * per_hour) {
    for (size_t i = 0; i < per_hour; ++i) {
      const auto& a = slices[i].viwid_err;
      const auto& b = slices[slices.size() - per_hour + i].viwid_err;
      first_hour.insert(first_hour.end(), a.begin(), a.end());
      last_hour.insert(last_hour.end(), b.begin(), b.end());
    }
  }
  const bool hours_compared = !first_hour.empty() && !last_hour.empty();
  std::vector<double> all_viwid, all_odometry;  // the whole run
  for (const Slice& s : slices) {
    all_viwid.insert(all_viwid.end(), s.viwid_err.begin(), s.viwid_err.end());
    all_odometry.insert(all_odometry.end(), s.odometry_err.begin(), s.odometry_err.end());
  }
  const bool last_hour_ok = hours_compared && Median(last_hour) <= Median(first_hour) &&
                            Percentile(last_hour, 0.9) <= Percentile(first_hour, 0.9);
  const bool growth_ok = std::isfinite(rss_growth) && rss_growth <= args.growth_limit_mb_h;
  const double data_s = samples.back().data_s;

  // Text report.
  std::printf(
      "viwid soak: %.2f h of simulated office (%s odometry %.0f Hz, %s), replayed in %.0f s "
      "(%.0fx real time), max_outstanding %zu\n",
      data_s / 3600, sim::ToString(args.odometry), args.odometry_rate_hz,
      args.csi ? "raw CSI through the daemon's frontend" : "simulated bearings",
      samples.back().wall_s, data_s / samples.back().wall_s, args.max_outstanding);
  std::printf("odometry sent %zu, poses received %zu, dropped %llu, rejected %llu (%s)\n\n",
              odometry_sent, poses, static_cast<unsigned long long>(dropped),
              static_cast<unsigned long long>(rejected), reasons.c_str());
  std::printf("RSS over sensor time (every %.0f s of data):\n%8s %8s %8s %9s %10s\n", args.sample_s,
              "data_min", "wall_s", "cpu_s", "rss_MB", "heap_MB");
  for (const Sample& s : samples) {
    std::printf("%8.1f %8.1f %8.1f %9.2f %10.2f\n", s.data_s / 60, s.wall_s, s.cpu_s, s.rss_mb,
                s.heap_in_use_mb);
  }
  std::printf("\nper %.0f-min slice of sensor time:\n", args.slice_s / 60);
  std::printf(
      "| slice | data min | wall s | cpu s | load | solves | solve med/p99 ms | "
      "pose latency med/p99 ms | viwid XY med/p90 m | odometry XY med/p90 m | "
      "aligned med m, yaw deg, shift m | AP XY err med/max m | RSS MB |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (size_t i = 0; i < slices.size(); ++i) {
    const Slice& s = slices[i];
    const Alignment al = AlignSe2(s.estimate_xy, s.truth_xy);
    std::printf(
        "| %zu | %.0f-%.0f | %.1f | %.2f | %.1f | %llu | %.2f / %.2f | %.2f / %.2f | "
        "%.3f / %.3f | %.3f / %.3f | %.3f, %.2f, %.2f | %.2f / %.2f | %.1f |\n",
        i, i * args.slice_s / 60, (i + 1) * args.slice_s / 60, s.wall_s, s.cpu_s, s.load,
        static_cast<unsigned long long>(s.solves), s.solve_median_ms, s.solve_p99_ms,
        Median(s.latency_ms), Percentile(s.latency_ms, 0.99), Median(s.viwid_err),
        Percentile(s.viwid_err, 0.9), Median(s.odometry_err), Percentile(s.odometry_err, 0.9),
        al.aligned_median_m, al.yaw_deg, al.shift_m, s.ap_err_median_m, s.ap_err_max_m,
        s.rss_mb_end);
  }
  auto join = [](const std::vector<std::string>& v) {
    std::string out;
    for (const auto& x : v) out += (out.empty() ? "" : ",") + x;
    return out.empty() ? std::string("none") : out;
  };
  std::printf(
      "\npeak RSS %.1f MB; growth after %.0f min of warm-up: RSS %.3f MB/h, heap in use "
      "%.3f MB/h (target <= %.1f MB/h): %s\n",
      hwm / 1e6, args.warmup_s / 60, rss_growth, heap_growth, args.growth_limit_mb_h,
      growth_ok ? "MET" : "NOT MET");
  std::printf("slices slower than the first by > %.0f%% (solve median, daemon CPU): %s: %s\n",
              tol * 100, join(slower).c_str(), slower.empty() ? "MET" : "NOT MET");
  std::printf(
      "(not judged: slices whose pose latency p99 or solve p99 exceed the first's by > "
      "%.0f%%: %s)\n",
      tol * 100, join(slower_tail).c_str());
  std::printf("slices less accurate than the first by > %.0f%% (viwid XY median/p90): %s: %s\n",
              tol * 100, join(less_accurate).c_str(), less_accurate.empty() ? "MET" : "NOT MET");
  std::printf("whole run: viwid XY median %.3f m, p90 %.3f m; odometry alone %.3f m, %.3f m\n",
              Median(all_viwid), Percentile(all_viwid, 0.9), Median(all_odometry),
              Percentile(all_odometry, 0.9));
  if (hours_compared) {
    std::printf("last hour vs first hour, viwid XY median %.3f vs %.3f m, p90 %.3f vs %.3f m: %s\n",
                Median(last_hour), Median(first_hour), Percentile(last_hour, 0.9),
                Percentile(first_hour, 0.9), last_hour_ok ? "MET" : "NOT MET");
  }

  // JSON.
  auto list = [](const std::vector<std::string>& v) {
    std::string out;
    for (const auto& x : v) out += (out.empty() ? "" : ", ") + x;
    return "[" + out + "]";
  };
  std::ostringstream o;
  o << "{\"data_s\": " << Num(data_s) << ", \"wall_s\": " << Num(samples.back().wall_s)
    << ", \"input\": \"" << (args.csi ? "csi" : "bearings") << "\", \"odometry\": \""
    << sim::ToString(args.odometry) << "\", \"odometry_rate_hz\": " << Num(args.odometry_rate_hz)
    << ", \"max_outstanding\": " << args.max_outstanding << ", \"odometry_sent\": " << odometry_sent
    << ", \"poses_received\": " << poses << ", \"dropped\": " << dropped
    << ", \"rejected\": " << rejected << ", \"rejections\": \"" << reasons
    << "\", \"peak_rss_mb\": " << Num(hwm / 1e6) << ", \"final_rss_mb\": " << Num(rss / 1e6)
    << ", \"warmup_s\": " << Num(args.warmup_s)
    << ", \"rss_growth_mb_per_hour\": " << Num(rss_growth)
    << ", \"heap_growth_mb_per_hour\": " << Num(heap_growth)
    << ", \"growth_ok\": " << (growth_ok ? "true" : "false")
    << ", \"slower_slices\": " << list(slower) << ", \"slower_tail_slices\": " << list(slower_tail)
    << ", \"less_accurate_slices\": " << list(less_accurate)
    << ", \"slices_ok\": " << (slower.empty() && less_accurate.empty() ? "true" : "false")
    << ", \"viwid_xy_median_m\": " << Num(Median(all_viwid))
    << ", \"viwid_xy_p90_m\": " << Num(Percentile(all_viwid, 0.9))
    << ", \"odometry_xy_median_m\": " << Num(Median(all_odometry))
    << ", \"odometry_xy_p90_m\": " << Num(Percentile(all_odometry, 0.9));
  if (hours_compared) {
    o << ", \"first_hour_xy_median_m\": " << Num(Median(first_hour))
      << ", \"first_hour_xy_p90_m\": " << Num(Percentile(first_hour, 0.9))
      << ", \"last_hour_xy_median_m\": " << Num(Median(last_hour))
      << ", \"last_hour_xy_p90_m\": " << Num(Percentile(last_hour, 0.9))
      << ", \"last_hour_ok\": " << (last_hour_ok ? "true" : "false");
  }
  o << ", \"samples\": [";
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    o << (i ? ", " : "") << "{\"data_s\": " << Num(s.data_s) << ", \"wall_s\": " << Num(s.wall_s)
      << ", \"cpu_s\": " << Num(s.cpu_s) << ", \"rss_mb\": " << Num(s.rss_mb)
      << ", \"heap_in_use_mb\": " << Num(s.heap_in_use_mb) << "}";
  }
  o << "], \"slices\": [";
  for (size_t i = 0; i < slices.size(); ++i) {
    const Slice& s = slices[i];
    const Alignment al = AlignSe2(s.estimate_xy, s.truth_xy);
    o << (i ? ", " : "") << "{\"start_s\": " << Num(i * args.slice_s)
      << ", \"wall_s\": " << Num(s.wall_s) << ", \"cpu_s\": " << Num(s.cpu_s)
      << ", \"load_average_1min\": " << Num(s.load) << ", \"solves\": " << s.solves
      << ", \"solve_ms_median\": " << Num(s.solve_median_ms)
      << ", \"solve_ms_p99\": " << Num(s.solve_p99_ms)
      << ", \"pose_latency_ms_median\": " << Num(Median(s.latency_ms))
      << ", \"pose_latency_ms_p99\": " << Num(Percentile(s.latency_ms, 0.99))
      << ", \"viwid_xy_median_m\": " << Num(Median(s.viwid_err))
      << ", \"viwid_xy_p90_m\": " << Num(Percentile(s.viwid_err, 0.9))
      << ", \"odometry_xy_median_m\": " << Num(Median(s.odometry_err))
      << ", \"odometry_xy_p90_m\": " << Num(Percentile(s.odometry_err, 0.9))
      << ", \"viwid_xy_aligned_median_m\": " << Num(al.aligned_median_m)
      << ", \"alignment_yaw_deg\": " << Num(al.yaw_deg)
      << ", \"alignment_shift_m\": " << Num(al.shift_m)
      << ", \"ap_xy_err_median_m\": " << Num(s.ap_err_median_m)
      << ", \"ap_xy_err_max_m\": " << Num(s.ap_err_max_m) << ", \"poses\": " << s.viwid_err.size()
      << ", \"num_aps\": " << s.num_aps << ", \"rss_mb_end\": " << Num(s.rss_mb_end) << "}";
  }
  o << "]}";
  if (!args.json.empty()) std::ofstream(args.json) << o.str() << "\n";
  return ok && status ? 0 : 1;
}
