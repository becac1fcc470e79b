#include "viwid/csi/calibration_estimate.h"

#include <algorithm>
#include <cmath>

#include "viwid/csi/hermitian_eigen.h"
#include "viwid/csi/packet_check.h"
#include "viwid/csi/pcab.h"
#include "viwid/csi/subcarriers.h"

namespace viwid::csi {
namespace {

// Correction c = a / U of one principal eigenvector, scaled to c_0 = 1.
// False if U has (numerically) no power on some antenna.
bool CorrectionFromEigenvector(const Eigen::VectorXcd& u, const Eigen::VectorXcd& a,
                               Eigen::VectorXcd* c) {
  const double floor = 1e-6 * u.cwiseAbs().maxCoeff();
  if (!(floor > 0.0) || (u.cwiseAbs().array() <= floor).any()) return false;
  *c = a.cwiseQuotient(u);
  *c /= (*c)(0);
  return true;
}

struct Group {
  double azimuth = 0.0;
  double wavelength = 0.0;
  std::vector<const CsiPacket*> packets;
  std::vector<PacketInfo> infos;
};

}  // namespace

CalibrationEstimate EstimateCalibration(const ArrayGeometry& array,
                                        const std::vector<CalibrationSample>& samples,
                                        const CalibrationEstimateOptions& options) {
  CalibrationEstimate out;
  const int m = array.num_antennas();
  // Pool consecutive samples of one transmitter with (nearly) the same bearing.
  std::vector<Group> groups;
  const std::vector<int>* table = nullptr;  // per-subcarrier mode: the first packet's tones
  for (const CalibrationSample& s : samples) {
    PacketInfo info;
    if (CheckPacket(s.packet, m, &info) != PacketResult::kAccepted ||
        !std::isfinite(s.true_azimuth_rad)) {
      ++out.packets_rejected;
      continue;
    }
    if (options.per_subcarrier) {
      if (!table) table = info.subcarriers;
      if (*info.subcarriers != *table) {
        ++out.packets_rejected;
        continue;
      }
    }
    const double lambda = kSpeedOfLight / info.center_frequency_hz;
    const bool join = !groups.empty() &&
                      groups.back().packets.back()->transmitter == s.packet.transmitter &&
                      std::abs(WrapAngle(s.true_azimuth_rad - groups.back().azimuth)) <=
                          options.group_tolerance_rad &&
                      groups.back().wavelength == lambda &&
                      static_cast<int>(groups.back().packets.size()) < options.max_group_packets;
    if (!join) {
      groups.emplace_back();
      groups.back().azimuth = s.true_azimuth_rad;
      groups.back().wavelength = lambda;
    }
    groups.back().packets.push_back(&s.packet);
    groups.back().infos.push_back(info);
    ++out.packets_used;
  }
  if (groups.empty()) {
    out.error = "no usable packets (" + std::to_string(out.packets_rejected) + " rejected)";
    return out;
  }
  const int k_count = options.per_subcarrier ? static_cast<int>(table->size()) : 1;
  Eigen::MatrixXcd sum = Eigen::MatrixXcd::Zero(m, k_count);
  std::vector<Eigen::MatrixXcd> per_group;  // corrections, for the spread
  std::vector<double> weights;
  HermitianEigen solver;
  for (const Group& g : groups) {
    Eigen::MatrixXcd c_group(m, k_count);
    double weight = 0.0;
    bool ok = true;
    if (!options.per_subcarrier) {
      Eigen::MatrixXcd r = Eigen::MatrixXcd::Zero(m, m), ri;
      for (size_t i = 0; i < g.packets.size(); ++i) {
        PacketCovariance(*g.packets[i], g.infos[i], nullptr, &ri);
        r += ri;
      }
      Eigen::VectorXcd c;
      ok = solver.Compute(r) &&
           CorrectionFromEigenvector(solver.vectors().col(m - 1),
                                     array.Steering(g.azimuth, g.wavelength), &c);
      if (ok) c_group.col(0) = c;
      weight = ok ? EigenQuality(solver.values()) : 0.0;
    } else {
      // One covariance per subcarrier over the group's packets and streams.
      std::vector<Eigen::MatrixXcd> r(static_cast<size_t>(k_count), Eigen::MatrixXcd::Zero(m, m));
      CsiMatrix x;
      for (size_t i = 0; i < g.packets.size(); ++i) {
        BuildCsiMatrix(*g.packets[i], g.infos[i], nullptr, options.nexmon_subband_fix, &x);
        for (int s = 0; s < x.num_tx; ++s) {
          for (int j = 0; j < k_count; ++j) {
            const Eigen::VectorXcd v = x.h.col(s * k_count + j).cast<std::complex<double>>();
            r[static_cast<size_t>(j)] += v * v.adjoint();
          }
        }
      }
      // Pool neighbours: pooled[j] = sum of r over [j - w, j + w] (prefix sums).
      const int w = std::max(0, options.subcarrier_pooling);
      std::vector<Eigen::MatrixXcd> prefix(static_cast<size_t>(k_count) + 1, Eigen::MatrixXcd::Zero(m, m));
      for (int j = 0; j < k_count; ++j) prefix[static_cast<size_t>(j) + 1] = prefix[static_cast<size_t>(j)] + r[static_cast<size_t>(j)];
      for (int j = 0; j < k_count; ++j) {
        const int lo = std::max(0, j - w), hi = std::min(k_count, j + w + 1);
        r[static_cast<size_t>(j)] = prefix[static_cast<size_t>(hi)] - prefix[static_cast<size_t>(lo)];
      }
      const double fc = kSpeedOfLight / g.wavelength;
      for (int j = 0; j < k_count && ok; ++j) {
        const double lambda_k = kSpeedOfLight / (fc + (*table)[j] * kSubcarrierSpacingHz);
        Eigen::VectorXcd c;
        ok = solver.Compute(r[static_cast<size_t>(j)]) &&
             CorrectionFromEigenvector(solver.vectors().col(m - 1),
                                       array.Steering(g.azimuth, lambda_k), &c);
        if (ok) c_group.col(j) = c;
        weight += ok ? EigenQuality(solver.values()) / k_count : 0.0;
      }
    }
    if (!ok || !(weight > 0.0)) continue;
    sum += weight * c_group;
    per_group.push_back(c_group);
    weights.push_back(weight);
  }
  out.groups = static_cast<int>(per_group.size());
  if (per_group.empty()) {
    out.error = "no group gave a usable principal eigenvector";
    return out;
  }
  double total_weight = 0.0;
  for (double w : weights) total_weight += w;
  Eigen::MatrixXcd c = sum / total_weight;
  const double mean_abs = c.cwiseAbs().mean();
  if (!(mean_abs > 0.0) || !c.allFinite()) {
    out.error = "corrections cancelled out (inconsistent bearings?)";
    return out;
  }
  c /= mean_abs;
  double spread = 0.0;
  for (const Eigen::MatrixXcd& cg : per_group) {
    for (Eigen::Index i = 0; i < cg.size(); ++i) {
      const double d = std::arg(cg(i) / c(i));
      spread += d * d;
    }
  }
  out.phase_spread_rad = std::sqrt(spread / (static_cast<double>(per_group.size()) * c.size()));
  if (!options.per_subcarrier) {
    std::vector<std::complex<double>> g(c.data(), c.data() + m);
    out.calibration = Calibration::PerAntenna(g);
  } else {
    out.calibration = Calibration::PerSubcarrier(*table, c, &out.error);
  }
  return out;
}

}  // namespace viwid::csi
