// Bearing error of each algorithm on the same simulated multipath sets
// (bench tool, not a test): for every regime one set of windows (direct path
// + 3..6 reflections, the array moving 0.3 m/s, random common phase and STO
// per packet, 20 dB SNR), fed to every algorithm through the Frontend.
// Prints median / 80th / 90th percentile absolute errors; --json FILE writes
// them as JSON.
//
//   csi_accuracy [--trials N] [--regime NAME|all] [--snr DB] [--seed S]
//                [--music-threshold T] [--json FILE]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "../../csi_frontend/multipath_eval.h"
#include "viwid/csi/subcarriers.h"

using namespace viwid::csi;

namespace {

struct Regime {
  const char* name;
  const char* description;
  eval::SetConfig config;
};

std::vector<Regime> Regimes(int trials, double snr, uint64_t seed) {
  std::vector<Regime> r;
  auto add = [&](const char* name, const char* description, Bandwidth bw, double min_ns,
                 double max_ns, bool linear, bool nlos, bool room = false) {
    eval::SetConfig c;
    c.trials = trials;
    c.snr_db = snr;
    c.seed = seed;
    c.bandwidth = bw;
    c.channel = bw == Bandwidth::k80MHz ? 42 : bw == Bandwidth::k40MHz ? 38 : 36;
    c.multipath.min_excess_delay_s = min_ns * 1e-9;
    c.multipath.max_excess_delay_s = max_ns * 1e-9;
    c.linear = linear;
    c.multipath.nlos = nlos;
    c.room = room;
    r.push_back({name, description, c});
  };
  add("square80_resolvable", "square, 80 MHz, excess delays 5-60 ns", Bandwidth::k80MHz, 5, 60, false, false);
  add("square80_close", "square, 80 MHz, excess delays 0-15 ns", Bandwidth::k80MHz, 0, 15, false, false);
  add("square40_resolvable", "square, 40 MHz, excess delays 5-60 ns", Bandwidth::k40MHz, 5, 60, false, false);
  add("square20_resolvable", "square, 20 MHz, excess delays 5-60 ns", Bandwidth::k20MHz, 5, 60, false, false);
  add("square20_close", "square, 20 MHz, excess delays 0-15 ns", Bandwidth::k20MHz, 0, 15, false, false);
  add("linear80_resolvable", "linear l/2, 80 MHz, 5-60 ns, |az| <= 80 deg", Bandwidth::k80MHz, 5, 60, true, false);
  add("room80", "square, 80 MHz, 12x9x3 m room, image sources", Bandwidth::k80MHz, 0, 0, false, false, true);
  add("room20", "square, 20 MHz, 12x9x3 m room, image sources", Bandwidth::k20MHz, 0, 0, false, false, true);
  add("square80_nlos", "square, 80 MHz, 5-60 ns, direct path x0.1", Bandwidth::k80MHz, 5, 60, false, true);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 300;
  double snr = 20.0, music_threshold = 0.5;
  uint64_t seed = 1;
  std::string json, only = "all";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--trials") trials = std::atoi(next());
    else if (a == "--snr") snr = std::atof(next());
    else if (a == "--seed") seed = std::strtoull(next(), nullptr, 10);
    else if (a == "--regime") only = next();
    else if (a == "--music-threshold") music_threshold = std::atof(next());
    else if (a == "--json") json = next();
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (trials < 1) return 2;
  struct Row {
    const char* name;
    Algorithm algorithm;
    int window;  // 0 = the whole 0.5 s window
    Fft2dPeak peak;
  };
  const Row rows[] = {
      {"pcab_window", Algorithm::kPcab, 0, Fft2dPeak::kStrongest},
      {"pcab_single_packet", Algorithm::kPcab, 1, Fft2dPeak::kStrongest},
      {"fft2d_window_strongest", Algorithm::kFft2d, 0, Fft2dPeak::kStrongest},
      {"fft2d_window_earliest", Algorithm::kFft2d, 0, Fft2dPeak::kEarliestStrong},
      {"fft2d_single_strongest", Algorithm::kFft2d, 1, Fft2dPeak::kStrongest},
      {"fft2d_single_earliest", Algorithm::kFft2d, 1, Fft2dPeak::kEarliestStrong},
      {"music_window", Algorithm::kMusic, 0, Fft2dPeak::kStrongest},
  };
  std::string out = "{\"trials\":" + std::to_string(trials) + ",\"snr_db\":" + std::to_string(snr) +
                    ",\"regimes\":[";
  bool first_regime = true;
  for (Regime& regime : Regimes(trials, snr, seed)) {
    if (only != "all" && only != regime.name) continue;
    const eval::SetConfig& c = regime.config;
    const std::vector<eval::Trial> set = eval::MakeSet(c);
    std::printf("\n## %s: %s; %d trials, %d packets per 0.5 s window, SNR %.0f dB\n", regime.name,
                regime.description, c.trials, c.packets_per_window, c.snr_db);
    std::printf("%-24s %9s %9s %9s\n", "algorithm", "median", "p80", "p90");
    out += std::string(first_regime ? "" : ",") + "{\"regime\":\"" + regime.name + "\",\"results\":[";
    first_regime = false;
    bool first = true;
    for (const Row& r : rows) {
      const int window = r.window == 0 ? c.packets_per_window : r.window;
      const std::vector<double> e =
          eval::Errors(c, set, r.algorithm, window, r.peak, music_threshold);
      const double med = eval::Percentile(e, 0.5), p80 = eval::Percentile(e, 0.8),
                   p90 = eval::Percentile(e, 0.9);
      std::printf("%-24s %8.2f° %8.2f° %8.2f°\n", r.name, med, p80, p90);
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "%s{\"name\":\"%s\",\"median_deg\":%.4f,\"p80_deg\":%.4f,\"p90_deg\":%.4f}",
                    first ? "" : ",", r.name, med, p80, p90);
      out += buf;
      first = false;
    }
    out += "]}";
  }
  out += "]}\n";
  if (!json.empty()) {
    std::ofstream f(json);
    f << out;
  }
  return 0;
}
