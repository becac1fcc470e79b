#include "viwid/csi/frontend.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>
#include <vector>

#include "viwid/csi/azimuth_search.h"
#include "viwid/csi/azimuth_search.h"
#include "viwid/csi/packet_check.h"

namespace viwid::csi {
namespace {

// a - b in ns, saturated: timestamps are untrusted and may be far apart.
int64_t ElapsedNs(int64_t a, int64_t b) {
  int64_t d = 0;
  if (__builtin_sub_overflow(a, b, &d)) {
    return a > b ? std::numeric_limits<int64_t>::max() : std::numeric_limits<int64_t>::min();
  }
  return d;
}

}  // namespace

std::string ValidateFrontendOptions(const FrontendOptions& o) {
  if (!(o.window_s > 0.0) || o.window_s > 60.0) return "window_s must be in (0, 60]";
  if (o.max_window_packets < 1 || o.max_window_packets > 100000) {
    return "max_window_packets must be in 1..100000";
  }
  if (o.min_window_packets < 1 || o.min_window_packets > o.max_window_packets) {
    return "min_window_packets must be in 1..max_window_packets";
  }
  // Each transmitter keeps a ring of per-packet covariances (and, for 2D-FFT,
  // the packets' CSI) this long.
  if (o.max_window_packets > 100000) return "max_window_packets must be <= 100000";
  if (!std::isfinite(o.emit_rate_hz) || o.emit_rate_hz > 1e6) return "emit_rate_hz must be finite";
  if (!std::isfinite(o.min_rssi_dbm)) return "min_rssi_dbm must be finite";
  if (o.max_transmitters < 1 || o.max_transmitters > 100000) {
    return "max_transmitters must be in 1..100000";
  }
  if (!(o.transmitter_idle_s >= 0.0)) return "transmitter_idle_s must be >= 0";
  if (o.recompute_every < 1) return "recompute_every must be >= 1";
  const EstimatorOptions& e = o.estimator;
  if (!AzimuthSearch::IsValidGridStep(e.grid_step_rad))
    return "grid_step_rad must be in [1e-4, 0.5]";
  if (!(e.refine_tolerance_rad > 0.0) || e.refine_tolerance_rad > e.grid_step_rad) {
    return "refine_tolerance_rad must be in (0, grid_step_rad]";
  }
  if (!(e.fft2d_earliest_threshold_db >= 0.0)) return "fft2d_earliest_threshold_db must be >= 0";
  if (e.fft2d_delay_oversample < 1 || e.fft2d_delay_oversample > 16) {
    return "fft2d_delay_oversample must be in 1..16";
  }
  if (!std::isfinite(e.fft2d_max_delay_s)) return "fft2d_max_delay_s must be finite";
  if (!(e.music_signal_threshold > 0.0) || e.music_signal_threshold > 1.0) {
    return "music_signal_threshold must be in (0, 1]";
  }
  return "";
}

// One transmitter's window: a ring of per-packet covariances R_i with their
// running sum, and (2D-FFT only) the packets' calibrated CSI.
struct Frontend::Transmitter {
  struct Entry {
    int64_t t_ns = 0;
    double rssi_dbm = 0.0;
    Eigen::MatrixXcd r;
  };
  std::vector<Entry> ring;  // grows on demand up to max_window_packets, slots reused
  size_t head = 0;          // oldest entry
  size_t size = 0;
  Eigen::MatrixXcd sum;
  double rssi_sum = 0.0;
  int updates = 0;  // since the last full recomputation
  std::deque<CsiMatrix> csi;
  int64_t last_t_ns = 0;
  bool has_packet = false;
  int64_t last_emit_ns = 0;
  bool emitted = false;
  uint64_t heard_seq = 0;  // counters_.packets at its newest packet: arrival order
  double center_frequency_hz = 0.0;
  Bandwidth bandwidth = Bandwidth::kUnknown;

  Entry& at(size_t i) { return ring[(head + i) % ring.size()]; }
  // The slot for a new newest entry (the caller has made room below capacity).
  Entry& Push(size_t capacity) {
    if (size == ring.size() && ring.size() < capacity) {
      std::rotate(ring.begin(), ring.begin() + static_cast<std::ptrdiff_t>(head), ring.end());
      head = 0;
      ring.resize(std::min(capacity, std::max<size_t>(8, 2 * ring.size())));
    }
    Entry& e = ring[(head + size) % ring.size()];
    ++size;
    return e;
  }
  const Entry& oldest() const { return ring[head]; }
  const Entry& newest() const { return ring[(head + size - 1) % ring.size()]; }

  void PopOldest() {
    Entry& e = ring[head];
    sum -= e.r;
    rssi_sum -= e.rssi_dbm;
    head = (head + 1) % ring.size();
    --size;
    if (!csi.empty()) csi.pop_front();
    if (size == 0) {
      sum.setZero();  // exactly, whatever round-off the sum carried
      rssi_sum = 0.0;
    } else if (e.r.real().trace() > kDominantRatio * sum.real().trace()) {
      // Adding a packet far stronger than the rest of the window rounded
      // away their low digits; subtracting it again leaves round-off of its
      // size (eps * its power), which would swamp the remaining packets.
      Recompute();
    }
  }
  // Power ratio beyond which a leaving packet triggers a recomputation: the
  // round-off it leaves is then at most ~1e-12 of the remaining power.
  static constexpr double kDominantRatio = 1e4;
  void Clear(int m) {
    head = 0;
    size = 0;
    sum.setZero(m, m);
    rssi_sum = 0.0;
    updates = 0;
    csi.clear();
    emitted = false;
  }
  void Recompute() {
    sum.setZero();
    rssi_sum = 0.0;
    for (size_t i = 0; i < size; ++i) {
      sum += at(i).r;
      rssi_sum += at(i).rssi_dbm;
    }
    updates = 0;
  }
};

Frontend::Frontend(FrontendOptions options, ArrayGeometry array,
                   std::optional<Calibration> calibration)
    : options_(std::move(options)), array_(std::move(array)), calibration_(std::move(calibration)) {
  const std::string why = ValidateFrontendOptions(options_);
  if (!why.empty()) throw std::invalid_argument("csi frontend options: " + why);
  if (calibration_ && calibration_->num_antennas() != array_.num_antennas()) {
    throw std::invalid_argument("csi frontend: calibration has " +
                                std::to_string(calibration_->num_antennas()) +
                                " antennas, the array " + std::to_string(array_.num_antennas()));
  }
  estimator_ = MakeBearingEstimator(options_.algorithm, array_, options_.estimator);
}

Frontend::~Frontend() = default;
Frontend::Frontend(Frontend&&) noexcept = default;
Frontend& Frontend::operator=(Frontend&&) noexcept = default;

size_t Frontend::num_transmitters() const { return transmitters_.size(); }

void Frontend::Reset() { transmitters_.clear(); }

Frontend::Transmitter* Frontend::FindOrCreate(const std::string& id, int64_t t_ns,
                                              PacketResult* why) {
  auto it = transmitters_.find(id);
  if (it != transmitters_.end()) return it->second.get();
  if (transmitters_.size() >= static_cast<size_t>(options_.max_transmitters)) {
    // Make room by dropping the longest-silent transmitter if it is idle.
    auto idlest = transmitters_.begin();
    for (auto j = transmitters_.begin(); j != transmitters_.end(); ++j) {
      if (j->second->last_t_ns < idlest->second->last_t_ns) idlest = j;
    }
    const double idle_s = 1e-9 * static_cast<double>(ElapsedNs(t_ns, idlest->second->last_t_ns));
    if (idle_s > options_.transmitter_idle_s) {
      transmitters_.erase(idlest);
      ++counters_.transmitters_dropped;
    } else {
      // Else one that has not yet reached a bearing gives way, the least
      // recently heard by arrival (sensor time is the sender's choice): a
      // flood of one-packet identities cycles through those and cannot keep
      // a real transmitter out; transmitters producing bearings keep theirs.
      auto victim = transmitters_.end();
      for (auto j = transmitters_.begin(); j != transmitters_.end(); ++j) {
        if (j->second->emitted) continue;
        if (victim == transmitters_.end() || j->second->heard_seq < victim->second->heard_seq) {
          victim = j;
        }
      }
      if (victim == transmitters_.end()) {
        *why = PacketResult::kTooManyTransmitters;
        return nullptr;
      }
      transmitters_.erase(victim);
      ++counters_.transmitters_evicted;
    }
  }
  auto tx = std::make_unique<Transmitter>();
  tx->Clear(array_.num_antennas());
  Transmitter* raw = tx.get();
  transmitters_.emplace(id, std::move(tx));
  return raw;
}

AddResult Frontend::AddPacket(const CsiPacket& p) {
  ++counters_.packets;
  AddResult out;
  auto reject = [&](PacketResult r) {
    ++counters_.by_result[static_cast<size_t>(r)];
    out.result = r;
    return out;
  };
  PacketInfo info;
  const PacketResult check = CheckPacket(p, array_.num_antennas(), &info);
  if (check != PacketResult::kAccepted) return reject(check);
  if (p.rssi_dbm < options_.min_rssi_dbm) return reject(PacketResult::kLowRssi);
  const Calibration* cal = calibration_ ? &*calibration_ : nullptr;
  // R_i before any state changes: finite samples beyond ~1e18 overflow the
  // float products of x x^H, and one inf/NaN R_i would poison the window
  // sum (inf - inf) until the next full recomputation.
  PacketCovariance(p, info, cal, &packet_r_);
  if (!packet_r_.allFinite()) return reject(PacketResult::kNonFinite);
  PacketResult why = PacketResult::kAccepted;
  Transmitter* tx = FindOrCreate(p.transmitter, p.t_ns, &why);
  if (!tx) return reject(why);
  tx->heard_seq = counters_.packets;
  if (tx->has_packet && p.t_ns <= tx->last_t_ns) {
    return reject(PacketResult::kTimestampNotIncreasing);
  }
  const int m = array_.num_antennas();
  if (tx->size > 0 &&
      (info.center_frequency_hz != tx->center_frequency_hz || info.bandwidth != tx->bandwidth)) {
    tx->Clear(m);  // a different channel: old covariances do not apply
    ++counters_.window_resets;
  }
  tx->center_frequency_hz = info.center_frequency_hz;
  tx->bandwidth = info.bandwidth;
  tx->last_t_ns = p.t_ns;
  tx->has_packet = true;
  // Slide the window: keep packets with t > t_new - window, at most max - 1 old ones.
  const auto window_ns = static_cast<int64_t>(std::llround(options_.window_s * 1e9));
  while (tx->size > 0 && (ElapsedNs(p.t_ns, tx->oldest().t_ns) >= window_ns ||
                          tx->size >= static_cast<size_t>(options_.max_window_packets))) {
    tx->PopOldest();
  }
  Transmitter::Entry& slot = tx->Push(static_cast<size_t>(options_.max_window_packets));
  slot.t_ns = p.t_ns;
  slot.rssi_dbm = p.rssi_dbm;
  slot.r.swap(packet_r_);  // the slot's old matrix becomes the next scratch
  tx->sum += slot.r;
  tx->rssi_sum += p.rssi_dbm;
  if (estimator_->needs_csi()) {
    tx->csi.emplace_back();
    BuildCsiMatrix(p, info, cal, options_.nexmon_subband_fix, &tx->csi.back());
  }
  if (++tx->updates >= options_.recompute_every) tx->Recompute();
  ++counters_.accepted;
  ++counters_.by_result[static_cast<size_t>(PacketResult::kAccepted)];

  if (tx->size < static_cast<size_t>(options_.min_window_packets)) return out;
  bool due = options_.emit_rate_hz <= 0.0 || !tx->emitted;
  if (!due) {
    const double since_s = 1e-9 * static_cast<double>(ElapsedNs(p.t_ns, tx->last_emit_ns));
    due = since_s * options_.emit_rate_hz >= 1.0 - 1e-9;
  }
  if (!due) return out;
  tx->emitted = true;
  tx->last_emit_ns = p.t_ns;
  out.bearing = Emit(p.transmitter, *tx);
  return out;
}

std::optional<Bearing> Frontend::Emit(const std::string& id, Transmitter& tx) {
  WindowView view;
  view.covariance = &tx.sum;
  view.packet_count = static_cast<int>(tx.size);
  view.wavelength_m = kSpeedOfLight / tx.center_frequency_hz;
  view.csi = &tx.csi;
  const std::optional<BearingEstimate> e = estimator_->Estimate(view);
  if (!e) {
    ++counters_.no_estimate;
    return std::nullopt;
  }
  ++counters_.bearings;
  Bearing b;
  const int64_t first = tx.oldest().t_ns, last = tx.newest().t_ns;
  b.t_ns = options_.timestamp == TimestampRule::kLastPacket ? last : first + (last - first) / 2;
  b.transmitter = id;
  b.azimuth_rad = e->azimuth_rad;
  b.quality = e->quality;
  b.packet_count = static_cast<int>(tx.size);
  b.front_back_ambiguous = array_.front_back_ambiguous();
  b.rssi_dbm = tx.rssi_sum / static_cast<double>(tx.size);
  return b;
}

std::optional<Bearing> Frontend::EstimateNow(const std::string& transmitter) {
  auto it = transmitters_.find(transmitter);
  if (it == transmitters_.end()) return std::nullopt;
  Transmitter& tx = *it->second;
  if (tx.size < static_cast<size_t>(options_.min_window_packets)) return std::nullopt;
  return Emit(transmitter, tx);
}

}  // namespace viwid::csi
