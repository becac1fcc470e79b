// Statistical multipath: a direct path plus a few reflections with random
// azimuths, excess delays, amplitudes and phases.
#include <cmath>

#include "viwid/sim/channel_sim.h"

namespace viwid::sim {

PathSet RandomMultipath(double direct_azimuth_rad, const MultipathOptions& o,
                        std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  auto between = [&](double a, double b) { return a + (b - a) * uni(rng); };
  PathSet set;
  const double a0 = std::sqrt(std::pow(10.0, o.direct_power_dbm / 10.0));
  Path direct;
  direct.gain = std::polar(a0 * (o.nlos ? o.nlos_direct_factor : 1.0), between(0.0, 2.0 * csi::kPi));
  direct.delay_s = o.direct_delay_s;
  direct.azimuth_rad = csi::WrapAngle(direct_azimuth_rad);
  direct.direct = true;
  set.paths.push_back(direct);
  std::uniform_int_distribution<int> count(o.min_reflections, std::max(o.min_reflections, o.max_reflections));
  const int n = count(rng);
  for (int i = 0; i < n; ++i) {
    Path r;
    // Azimuth uniform outside +-min_separation of the direct path.
    const double span = 2.0 * csi::kPi - 2.0 * o.min_separation_rad;
    r.azimuth_rad = csi::WrapAngle(direct_azimuth_rad + o.min_separation_rad + span * uni(rng));
    r.delay_s = o.direct_delay_s + between(o.min_excess_delay_s, o.max_excess_delay_s);
    r.gain = std::polar(a0 * between(o.min_rel_amplitude, o.max_rel_amplitude),
                        between(0.0, 2.0 * csi::kPi));
    set.paths.push_back(r);
  }
  return set;
}

}  // namespace viwid::sim
