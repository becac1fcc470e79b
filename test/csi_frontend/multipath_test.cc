// Multipath at 20 dB SNR (direct path + 3..6 reflections, 0.3 m/s array
// motion within the 0.5 s window, random common phase and STO per packet):
// PCAB over the window against a single packet and against the 2D-FFT
// baseline on the same packets. Which one is more accurate depends on
// whether the reflections are resolvable in delay (docs/csi_frontend.md
// has the full table from csi_accuracy); each test names its regime.
#include <gtest/gtest.h>

#include "multipath_eval.h"
#include "viwid/csi/subcarriers.h"

namespace viwid::csi {
namespace {

eval::SetConfig Regime(Bandwidth bw, double min_excess_ns, double max_excess_ns, uint64_t seed) {
  eval::SetConfig c;
  c.trials = 60;
  c.seed = seed;
  c.bandwidth = bw;
  c.channel = bw == Bandwidth::k20MHz ? 36 : 42;
  c.multipath.min_excess_delay_s = min_excess_ns * 1e-9;
  c.multipath.max_excess_delay_s = max_excess_ns * 1e-9;
  return c;
}

double Median(const eval::SetConfig& c, const std::vector<eval::Trial>& set, Algorithm a,
              int window, Fft2dPeak peak = Fft2dPeak::kStrongest) {
  return eval::Percentile(eval::Errors(c, set, a, window, peak), 0.5);
}

TEST(Multipath, WindowBeatsSinglePacket) {
  for (const Bandwidth bw : {Bandwidth::k80MHz, Bandwidth::k20MHz}) {
    const eval::SetConfig c = Regime(bw, 5, 60, 31);
    const std::vector<eval::Trial> set = eval::MakeSet(c);
    const double window = Median(c, set, Algorithm::kPcab, c.packets_per_window);
    const double single = Median(c, set, Algorithm::kPcab, 1);
    EXPECT_LT(window, single) << FftSize(bw);
    RecordProperty("pcab_window_median_deg_" + std::to_string(FftSize(bw)), std::to_string(window));
    RecordProperty("pcab_single_median_deg_" + std::to_string(FftSize(bw)), std::to_string(single));
  }
}

// The paper's comparison: PCAB's 0.5 s window against P2SLAM's per-packet
// 2D-FFT bearings, where reflections arrive within about one delay bin of
// the direct path (80 MHz, 0-15 ns; 20 MHz, 5-60 ns).
TEST(Multipath, PcabWindowNoWorseThanPerPacket2dFftWhenDelaysUnresolved) {
  const eval::SetConfig regimes[] = {Regime(Bandwidth::k80MHz, 0, 15, 32),
                                     Regime(Bandwidth::k20MHz, 5, 60, 33)};
  for (const eval::SetConfig& c : regimes) {
    const std::vector<eval::Trial> set = eval::MakeSet(c);
    const double pcab = Median(c, set, Algorithm::kPcab, c.packets_per_window);
    const double fft_strongest = Median(c, set, Algorithm::kFft2d, 1, Fft2dPeak::kStrongest);
    const double fft_earliest = Median(c, set, Algorithm::kFft2d, 1, Fft2dPeak::kEarliestStrong);
    EXPECT_LE(pcab, fft_strongest) << FftSize(c.bandwidth);
    EXPECT_LE(pcab, fft_earliest) << FftSize(c.bandwidth);
    RecordProperty("pcab_median_deg_" + std::to_string(FftSize(c.bandwidth)), std::to_string(pcab));
    RecordProperty("fft2d_per_packet_median_deg_" + std::to_string(FftSize(c.bandwidth)),
                   std::to_string(fft_strongest));
  }
}

// The limitation, kept as a check that the baseline is not crippled: at
// 80 MHz, reflections 5-60 ns late are resolved in delay, and the windowed
// 2D-FFT's bearing is far more accurate than PCAB's (which only averages
// them). PCAB's advantage there is compute, not accuracy.
TEST(Multipath, ResolvableDelaysFavourTheWindowed2dFft) {
  const eval::SetConfig c = Regime(Bandwidth::k80MHz, 5, 60, 34);
  const std::vector<eval::Trial> set = eval::MakeSet(c);
  const double pcab = Median(c, set, Algorithm::kPcab, c.packets_per_window);
  const double fft = Median(c, set, Algorithm::kFft2d, c.packets_per_window, Fft2dPeak::kEarliestStrong);
  EXPECT_LT(fft, 0.5 * pcab);
  RecordProperty("pcab_median_deg", std::to_string(pcab));
  RecordProperty("fft2d_window_median_deg", std::to_string(fft));
}

}  // namespace
}  // namespace viwid::csi
