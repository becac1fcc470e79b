#include "viwid/csi/packet_check.h"

#include <cmath>

#include "viwid/csi/subcarriers.h"

namespace viwid::csi {
namespace {

using RowStride = Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>;
using ConstStreamMap = Eigen::Map<const Eigen::MatrixXcf, 0, RowStride>;

// The M x N block of tx stream s inside the wire layout
// h[(n * M + m) * S + s]: rows m step by S, columns n by M * S.
ConstStreamMap StreamView(const CsiPacket& p, int m, int n, int s_count, int s) {
  return ConstStreamMap(p.h.data() + s, m, n, RowStride(m * s_count, s_count));
}

bool AscendingWithin(const std::vector<int>& k, int fft) {
  for (size_t i = 0; i < k.size(); ++i) {
    if (k[i] < -fft / 2 || k[i] >= fft / 2) return false;
    if (i > 0 && k[i] <= k[i - 1]) return false;
  }
  return true;
}

}  // namespace

PacketResult CheckPacket(const CsiPacket& p, int expected_rx, PacketInfo* info) {
  const int fft = FftSize(p.bandwidth);
  if (fft == 0) return PacketResult::kUnknownBandwidth;
  if (p.num_rx != expected_rx || p.num_rx < 1 || p.num_rx > kMaxRxAntennas || p.num_tx < 1 ||
      p.num_tx > kMaxTxStreams) {
    return PacketResult::kBadDimensions;
  }
  if (p.h.empty()) return PacketResult::kEmpty;
  const size_t per_subcarrier = static_cast<size_t>(p.num_rx) * static_cast<size_t>(p.num_tx);
  if (p.h.size() % per_subcarrier != 0) return PacketResult::kBadDimensions;
  const size_t n = p.h.size() / per_subcarrier;
  const std::vector<int>* table = nullptr;
  if (!p.subcarriers.empty()) {
    if (p.subcarriers.size() != n || !AscendingWithin(p.subcarriers, fft)) {
      return PacketResult::kBadDimensions;
    }
    table = &p.subcarriers;
  } else if (n == DataSubcarriers(p.bandwidth).size()) {
    table = &DataSubcarriers(p.bandwidth);
  } else if (n == FullFftSubcarriers(p.bandwidth).size()) {
    table = &FullFftSubcarriers(p.bandwidth);
  } else {
    return PacketResult::kBadDimensions;
  }
  // Every value finite, and not all zero (one vectorized pass each).
  const Eigen::Map<const Eigen::ArrayXf> v(reinterpret_cast<const float*>(p.h.data()),
                                           static_cast<Eigen::Index>(2 * p.h.size()));
  // (v * 0).sum() is 0 unless some value is inf or NaN; both reductions
  // vectorize (Eigen's allFinite()/all() do not, and cost more than R_i).
  if (!std::isfinite(p.rssi_dbm) || !std::isfinite(p.center_frequency_hz) ||
      (v * 0.0f).sum() != 0.0f) {
    return PacketResult::kNonFinite;
  }
  if (v.abs().maxCoeff() == 0.0f) return PacketResult::kAllZero;
  double fc = p.center_frequency_hz;
  if (fc != 0.0) {
    if (fc < 1e9 || fc > 10e9) return PacketResult::kUnknownChannel;
  } else {
    const std::optional<double> f = ChannelCenterFrequencyHz(p.channel);
    if (!f) return PacketResult::kUnknownChannel;
    fc = *f;
  }
  if (info) {
    info->num_rx = p.num_rx;
    info->num_tx = p.num_tx;
    info->num_subcarriers = static_cast<int>(n);
    info->bandwidth = p.bandwidth;
    info->center_frequency_hz = fc;
    info->subcarriers = table;
  }
  return PacketResult::kAccepted;
}

void BuildCsiMatrix(const CsiPacket& p, const PacketInfo& info, const Calibration* cal,
                    bool nexmon_fix, CsiMatrix* out) {
  const int m = info.num_rx, n = info.num_subcarriers, s_count = info.num_tx;
  out->h.resize(m, static_cast<Eigen::Index>(n) * s_count);
  for (int s = 0; s < s_count; ++s) {
    out->h.middleCols(static_cast<Eigen::Index>(s) * n, n) = StreamView(p, m, n, s_count, s);
  }
  const std::vector<int>& k = *info.subcarriers;
  if (nexmon_fix && info.bandwidth == Bandwidth::k80MHz) {
    for (int j = 0; j < n; ++j) {
      if (!IsNexmonFlippedSubcarrier(info.bandwidth, k[j])) continue;
      for (int s = 0; s < s_count; ++s) out->h.col(static_cast<Eigen::Index>(s) * n + j) *= -1.0f;
    }
  }
  if (cal) {
    for (int j = 0; j < n; ++j) {
      const Eigen::VectorXcf c = cal->gains().col(cal->ColumnFor(k[j])).cast<std::complex<float>>();
      for (int s = 0; s < s_count; ++s) {
        out->h.col(static_cast<Eigen::Index>(s) * n + j).array() *= c.array();
      }
    }
  }
  out->subcarriers = k;
  out->num_tx = s_count;
  out->bandwidth = info.bandwidth;
  out->center_frequency_hz = info.center_frequency_hz;
}

namespace {

// Four antennas, one stream: the floats of subcarrier n are the column
// g_n = (re x_0, im x_0, ..., re x_3, im x_3) of a column-major 8 x N real
// matrix. A = sum_n g_n g_n^T (8 x 8, real, one vectorized column update per
// entry of g_n) holds R: with x_m = a + jb, x_m' = c + jd,
//   x_m conj(x_m') = (ac + bd) + j (bc - ad)
//   R(m, m') = A(2m, 2m') + A(2m+1, 2m'+1) + j (A(2m+1, 2m') - A(2m, 2m'+1)).
// About 1.7x faster than the complex product in csi_bench.
void Covariance4(const std::complex<float>* h, int n, Eigen::MatrixXcd* r) {
  using Col8 = Eigen::Matrix<float, 8, 1>;
  Col8 acc[8];
  for (Col8& c : acc) c.setZero();
  const float* f = reinterpret_cast<const float*>(h);
  for (int j = 0; j < n; ++j) {
    const Eigen::Map<const Col8> g(f + 8 * j);
    for (int k = 0; k < 8; ++k) acc[k] += g * g(k);
  }
  r->resize(4, 4);
  for (int m = 0; m < 4; ++m) {
    for (int q = 0; q < 4; ++q) {
      (*r)(m, q) = std::complex<double>(acc[2 * q](2 * m) + acc[2 * q + 1](2 * m + 1),
                                        acc[2 * q](2 * m + 1) - acc[2 * q + 1](2 * m));
    }
  }
}

// Up to 16 x 16 without heap allocation.
using SmallCovariance =
    Eigen::Matrix<std::complex<float>, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRxAntennas, kMaxRxAntennas>;

}  // namespace

void PacketCovariance(const CsiPacket& p, const PacketInfo& info, const Calibration* cal,
                      Eigen::MatrixXcd* r) {
  const int m = info.num_rx, n = info.num_subcarriers, s_count = info.num_tx;
  // Per-subcarrier gains must touch every sample; per-antenna ones commute
  // with the sum and are applied to R afterwards (D R D^H, M^2 work).
  if (cal && cal->per_subcarrier()) {
    CsiMatrix x;
    BuildCsiMatrix(p, info, cal, false, &x);
    SmallCovariance rf = x.h * x.h.adjoint();
    *r = rf.cast<std::complex<double>>();
    return;
  }
  if (m == 4 && s_count == 1) {
    Covariance4(p.h.data(), n, r);
  } else {
    SmallCovariance rf = SmallCovariance::Zero(m, m);
    for (int s = 0; s < s_count; ++s) {
      const ConstStreamMap x = StreamView(p, m, n, s_count, s);
      rf.noalias() += x * x.adjoint();
    }
    *r = rf.cast<std::complex<double>>();
  }
  if (cal) {
    const Eigen::VectorXcd& c = cal->gains().col(0);
    *r = c.asDiagonal() * (*r) * c.conjugate().asDiagonal();
  }
}

}  // namespace viwid::csi
