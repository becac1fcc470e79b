#include "viwid/csi/layout_detect.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace viwid::csi {
namespace {

// Median and 90th percentile (nearest rank) of a non-empty list.
void LayoutPercentiles(std::vector<double> v, double* median, double* p90) {
  std::sort(v.begin(), v.end());
  *median = v[v.size() / 2];
  *p90 = v[std::min(v.size() - 1, static_cast<size_t>(0.9 * static_cast<double>(v.size())))];
}

// True bearing of `transmitter` at t: the sample of that transmitter nearest in time.
class TruthIndex {
 public:
  explicit TruthIndex(const std::vector<CalibrationSample>& samples) {
    for (const CalibrationSample& s : samples) {
      by_tx_[s.packet.transmitter].emplace_back(s.packet.t_ns, s.true_azimuth_rad);
    }
    for (auto& [tx, v] : by_tx_) std::stable_sort(v.begin(), v.end());
  }
  std::optional<double> At(const std::string& tx, int64_t t) const {
    auto it = by_tx_.find(tx);
    if (it == by_tx_.end() || it->second.empty()) return std::nullopt;
    const auto& v = it->second;
    auto hi = std::lower_bound(v.begin(), v.end(), std::make_pair(t, -1e300));
    if (hi == v.end()) return v.back().second;
    if (hi == v.begin()) return hi->second;
    auto lo = hi - 1;
    return (t - lo->first <= hi->first - t) ? lo->second : hi->second;
  }

 private:
  std::map<std::string, std::vector<std::pair<int64_t, double>>> by_tx_;
};

void ScoreCandidate(const ArrayGeometry& geometry, const std::vector<CalibrationSample>& samples,
           const FrontendOptions& options, const std::optional<Calibration>& calibration,
           const TruthIndex& truth, LayoutCandidate* c) {
  Frontend f(options, geometry, calibration);
  std::vector<double> errors;
  for (const CalibrationSample& s : samples) {
    const AddResult r = f.AddPacket(s.packet);
    if (!r.bearing) continue;
    const std::optional<double> t = truth.At(r.bearing->transmitter, r.bearing->t_ns);
    if (!t) continue;
    double e = std::abs(WrapAngle(r.bearing->azimuth_rad - *t));
    if (geometry.front_back_ambiguous()) {
      e = std::min(e, std::abs(WrapAngle(geometry.Mirror(r.bearing->azimuth_rad) - *t)));
    }
    errors.push_back(e);
  }
  c->bearings = static_cast<int>(errors.size());
  if (errors.empty()) {
    c->median_error_rad = c->p90_error_rad = kPi;
    return;
  }
  LayoutPercentiles(std::move(errors), &c->median_error_rad, &c->p90_error_rad);
}

bool SamePositions(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  for (size_t i = 0; i < a.size(); ++i) {
    if ((a[i] - b[i]).norm() > 1e-9) return false;
  }
  return true;
}

}  // namespace

bool LayoutCandidate::identity() const {
  if (mirrored) return false;
  for (size_t i = 0; i < order.size(); ++i) {
    if (order[i] != static_cast<int>(i)) return false;
  }
  return true;
}

LayoutDetection DetectLayout(const ArrayGeometry& configured,
                             const std::vector<CalibrationSample>& samples,
                             const FrontendOptions& options,
                             const std::optional<Calibration>& calibration) {
  LayoutDetection d;
  const int m = configured.num_antennas();
  if (m > kMaxLayoutDetectAntennas) {
    d.error = "layout detection handles up to " + std::to_string(kMaxLayoutDetectAntennas) +
              " antennas, the array has " + std::to_string(m);
    return d;
  }
  if (samples.empty()) {
    d.error = "no packets with a known bearing";
    return d;
  }
  d.packets = static_cast<int>(samples.size());
  const TruthIndex truth(samples);
  const std::vector<Eigen::Vector2d>& base = configured.positions();
  // Plain orders first, so that a geometry reachable both ways (any
  // mirror of a square is also a reordering) is described without a mirror.
  for (bool mirrored : {false, true}) {
    std::vector<int> order(static_cast<size_t>(m));
    std::iota(order.begin(), order.end(), 0);
    do {
      LayoutCandidate c;
      c.order = order;
      c.mirrored = mirrored;
      for (int row = 0; row < m; ++row) {
        Eigen::Vector2d p = base[static_cast<size_t>(order[static_cast<size_t>(row)])];
        if (mirrored) p.y() = -p.y();
        c.positions.push_back(p);
      }
      const bool seen = std::any_of(d.ranked.begin(), d.ranked.end(), [&](const LayoutCandidate& o) {
        return SamePositions(o.positions, c.positions);
      });
      if (seen) continue;
      std::optional<ArrayGeometry> g = ArrayGeometry::Custom(c.positions);
      if (!g) continue;  // cannot happen for a valid configured geometry
      g->set_body_T_array(configured.body_T_array());
      ScoreCandidate(*g, samples, options, calibration, truth, &c);
      if (c.identity()) d.configured = c;
      d.ranked.push_back(std::move(c));
    } while (std::next_permutation(order.begin(), order.end()));
  }
  std::stable_sort(d.ranked.begin(), d.ranked.end(),
                   [](const LayoutCandidate& a, const LayoutCandidate& b) {
                     return a.median_error_rad < b.median_error_rad;
                   });
  return d;
}

}  // namespace viwid::csi
