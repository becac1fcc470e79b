// An injected biased stretch (biased_stretch.h).
#include "biased_stretch.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace viwid::est::testing {

BiasedStretch BiasedStretch::Parse(const std::string& text) {
  const char* const usage = "--inject AP:START_S:LEN_S:OFFSET_DEG";
  BiasedStretch st;
  st.ap_id = text;
  std::string numbers;
  for (int field = 0; field < 3; ++field) {
    const size_t colon = st.ap_id.rfind(':');
    if (colon == std::string::npos) throw std::runtime_error(usage);
    numbers = st.ap_id.substr(colon + 1) + " " + numbers;
    st.ap_id.resize(colon);
  }
  std::stringstream ss(numbers);
  double offset_deg = 0.0;
  ss >> st.start_s >> st.length_s >> offset_deg;
  if (st.ap_id.empty() || !ss || !(st.length_s > 0.0)) throw std::runtime_error(usage);
  st.offset_rad = offset_deg * M_PI / 180.0;
  return st;
}

bool BiasedStretch::Apply(const std::string& ap, int64_t t_ns, int64_t t0_ns, double* azimuth,
                          double* rssi) const {
  const int64_t a = t0_ns + static_cast<int64_t>(start_s * 1e9);
  const int64_t b = a + static_cast<int64_t>(length_s * 1e9);
  if (ap != ap_id || t_ns < a || t_ns >= b) return false;
  *azimuth = std::remainder(*azimuth + offset_rad, 2.0 * M_PI);
  *rssi = std::max(*rssi, rssi_dbm);
  return true;
}

int InjectBiasedStretch(sim::SimulatedRun* run, const BiasedStretch& stretch) {
  if (run->odometry.empty()) return 0;
  const int64_t t0 = run->odometry.front().t_ns;
  int changed = 0;
  for (sim::SimulatedBearing& b : run->bearings) {
    if (!stretch.Apply(b.ap_id, b.t_ns, t0, &b.azimuth_rad, &b.rssi_dbm)) continue;
    b.in_bad_stretch = true;
    ++changed;
  }
  return changed;
}

}  // namespace viwid::est::testing
