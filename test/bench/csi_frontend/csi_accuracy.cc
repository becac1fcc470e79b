// Median bearing error of each algorithm on the same simulated multipath
// set (bench tool, not a test). Prints a table and, with --json FILE, writes
// the figures as JSON.
//
//   csi_accuracy [--trials N] [--snr DB] [--bw 20|40|80] [--linear] [--nlos]
//                [--seed S] [--json FILE]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "../../csi_frontend/multipath_eval.h"
#include "viwid/csi/subcarriers.h"

using namespace viwid::csi;

int main(int argc, char** argv) {
  eval::SetConfig c;
  c.trials = 300;
  std::string json;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--trials") c.trials = std::atoi(next());
    else if (a == "--snr") c.snr_db = std::atof(next());
    else if (a == "--seed") c.seed = std::strtoull(next(), nullptr, 10);
    else if (a == "--linear") c.linear = true;
    else if (a == "--nlos") c.multipath.nlos = true;
    else if (a == "--json") json = next();
    else if (a == "--delay-ns") {
      c.multipath.min_excess_delay_s = 1e-9 * std::atof(next());
      c.multipath.max_excess_delay_s = 1e-9 * std::atof(next());
    } else if (a == "--rel-amp") {
      c.multipath.min_rel_amplitude = std::atof(next());
      c.multipath.max_rel_amplitude = std::atof(next());
    } else if (a == "--reflections") {
      c.multipath.min_reflections = std::atoi(next());
      c.multipath.max_reflections = std::atoi(next());
    } else if (a == "--speed") c.speed_mps = std::atof(next());
    else if (a == "--bw") {
      const int bw = std::atoi(next());
      c.bandwidth = bw == 20 ? Bandwidth::k20MHz : bw == 40 ? Bandwidth::k40MHz : Bandwidth::k80MHz;
    } else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (c.trials < 1) return 2;
  const std::vector<eval::Trial> set = eval::MakeSet(c);
  struct Row {
    const char* name;
    Algorithm algorithm;
    int window;
    Fft2dPeak peak;
  };
  const Row rows[] = {
      {"pcab_window", Algorithm::kPcab, c.packets_per_window, Fft2dPeak::kStrongest},
      {"pcab_single_packet", Algorithm::kPcab, 1, Fft2dPeak::kStrongest},
      {"fft2d_window_strongest", Algorithm::kFft2d, c.packets_per_window, Fft2dPeak::kStrongest},
      {"fft2d_window_earliest", Algorithm::kFft2d, c.packets_per_window, Fft2dPeak::kEarliestStrong},
      {"fft2d_single_strongest", Algorithm::kFft2d, 1, Fft2dPeak::kStrongest},
      {"music_window", Algorithm::kMusic, c.packets_per_window, Fft2dPeak::kStrongest},
  };
  std::printf("# %d trials, %d packets/window, SNR %.1f dB, %s array, %d MHz, %s\n", c.trials,
              c.packets_per_window, c.snr_db, c.linear ? "linear" : "square",
              FftSize(c.bandwidth) * 5 / 16, c.multipath.nlos ? "NLOS" : "LOS");
  std::printf("%-24s %10s %10s %10s\n", "algorithm", "median", "p80", "p90");
  std::string out = "{\"trials\":" + std::to_string(c.trials) + ",\"snr_db\":" + std::to_string(c.snr_db) +
                    ",\"results\":[";
  bool first = true;
  for (const Row& r : rows) {
    const std::vector<double> e = eval::Errors(c, set, r.algorithm, r.window, r.peak);
    const double med = eval::Percentile(e, 0.5), p80 = eval::Percentile(e, 0.8),
                 p90 = eval::Percentile(e, 0.9);
    std::printf("%-24s %9.2f° %9.2f° %9.2f°\n", r.name, med, p80, p90);
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s{\"name\":\"%s\",\"median_deg\":%.4f,\"p80_deg\":%.4f,\"p90_deg\":%.4f}",
                  first ? "" : ",", r.name, med, p80, p90);
    out += buf;
    first = false;
  }
  out += "]}\n";
  if (!json.empty()) {
    std::ofstream f(json);
    f << out;
  }
  return 0;
}
