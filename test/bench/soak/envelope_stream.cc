#include "envelope_stream.h"

#include <cstdint>

namespace viwid::daemon::testing {

EnvelopeStream::EnvelopeStream(const sim::SimulatedRun& run, bool csi, double csi_rate,
                               uint64_t seed)
    : run_(run) {
  if (csi) {
    csi_ = std::make_unique<CsiSynthesizer>(run, 20, 25.0, seed);
    period_ns_ = 1e9 / csi_rate;
    for (size_t ap = 0; ap < run.aps.size(); ++ap) {
      next_csi_.push_back(static_cast<double>(run.truth.front().t_ns) +
                          period_ns_ * Jitter() * static_cast<double>(ap) /
                              static_cast<double>(run.aps.size()));
    }
  }
}

bool EnvelopeStream::Next(v1::Envelope* e, size_t* odometry_index) {
  *odometry_index = SIZE_MAX;
  const int64_t end = run_.truth.back().t_ns;
  const int64_t t_odo = odo_ < run_.odometry.size() ? run_.odometry[odo_].t_ns : INT64_MAX;
  int64_t t_other = INT64_MAX;
  size_t ap = 0;
  if (csi_) {
    for (size_t a = 0; a < next_csi_.size(); ++a) {
      const auto t = static_cast<int64_t>(next_csi_[a]);
      if (t < end && t < t_other) {
        t_other = t;
        ap = a;
      }
    }
  } else if (bearing_ < run_.bearings.size()) {
    t_other = run_.bearings[bearing_].t_ns;
  }
  if (t_odo == INT64_MAX && t_other == INT64_MAX) return false;
  if (t_other < t_odo) {
    if (csi_) {
      *e = csi_->Packet(ap, t_other);
      next_csi_[ap] += period_ns_ * Jitter();
    } else {
      *e = BearingEnvelope(run_.bearings[bearing_++]);
    }
    return true;
  }
  *e = OdometryEnvelope(run_.odometry[odo_]);
  *odometry_index = odo_++;
  return true;
}

}  // namespace viwid::daemon::testing
