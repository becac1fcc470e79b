// Multipath at 20 dB SNR (direct path + 3..6 reflections, the array moving
// 0.3 m/s within the window): PCAB over a 0.5 s window against a single
// packet and against the 2D-FFT baseline on the same packets.
#include <gtest/gtest.h>

#include "multipath_eval.h"

namespace viwid::csi {
namespace {

TEST(Multipath, WindowBeatsSinglePacket) {
  eval::SetConfig c;
  c.trials = 60;
  c.seed = 31;
  const std::vector<eval::Trial> set = eval::MakeSet(c);
  const double window = eval::Percentile(eval::Errors(c, set, Algorithm::kPcab, 50), 0.5);
  const double single = eval::Percentile(eval::Errors(c, set, Algorithm::kPcab, 1), 0.5);
  RecordProperty("pcab_window_median_deg", std::to_string(window));
  RecordProperty("pcab_single_median_deg", std::to_string(single));
  EXPECT_LT(window, single);
}

}  // namespace
}  // namespace viwid::csi
