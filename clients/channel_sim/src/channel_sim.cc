#include "viwid/sim/channel_sim.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "viwid/csi/subcarriers.h"

namespace viwid::sim {

using csi::kPi;
using csi::kSpeedOfLight;

int PathSet::DirectIndex() const {
  for (size_t i = 0; i < paths.size(); ++i) {
    if (paths[i].direct) return static_cast<int>(i);
  }
  return -1;
}

double PathSet::PowerDbm() const {
  double p = 0.0;
  for (const Path& path : paths) p += std::norm(path.gain);
  return p > 0.0 ? 10.0 * std::log10(p) : -std::numeric_limits<double>::infinity();
}

ChannelSimulator::ChannelSimulator(RadioConfig radio, Impairments impairments)
    : radio_(std::move(radio)), impairments_(std::move(impairments)) {
  const std::optional<double> fc = csi::ChannelCenterFrequencyHz(radio_.channel);
  if (!fc) throw std::invalid_argument("channel_sim: unknown channel " + std::to_string(radio_.channel));
  if (csi::FftSize(radio_.bandwidth) == 0) throw std::invalid_argument("channel_sim: unknown bandwidth");
  if (radio_.num_tx < 1 || radio_.num_tx > 8) throw std::invalid_argument("channel_sim: num_tx 1..8");
  fc_ = *fc;
  subcarriers_ = radio_.full_fft ? csi::FullFftSubcarriers(radio_.bandwidth)
                                 : csi::DataSubcarriers(radio_.bandwidth);
}

csi::CsiPacket ChannelSimulator::Packet(const csi::ArrayGeometry& array, const PathSet& paths,
                                        double snr_db, int64_t t_ns,
                                        std::mt19937_64& rng) const {
  const int m_count = array.num_antennas();
  const int n_count = static_cast<int>(subcarriers_.size());
  const int s_count = radio_.num_tx;
  if (!impairments_.antenna_gain.empty() &&
      static_cast<int>(impairments_.antenna_gain.size()) != m_count) {
    throw std::invalid_argument("channel_sim: antenna_gain size differs from the array");
  }
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double phi0 = impairments_.random_common_phase ? 2.0 * kPi * uni(rng) : 0.0;
  const double sto = impairments_.max_sto_s * (2.0 * uni(rng) - 1.0);

  // Per-antenna delay of every path: exact if given, else plane wave.
  std::vector<std::vector<double>> tau(paths.paths.size());
  for (size_t k = 0; k < paths.paths.size(); ++k) {
    const Path& p = paths.paths[k];
    if (!p.antenna_delay_s.empty()) {
      if (static_cast<int>(p.antenna_delay_s.size()) != m_count) {
        throw std::invalid_argument("channel_sim: antenna_delay_s size differs from the array");
      }
      tau[k] = p.antenna_delay_s;
      continue;
    }
    const double ce = std::cos(p.elevation_rad);
    const Eigen::Vector2d u(std::cos(p.azimuth_rad) * ce, std::sin(p.azimuth_rad) * ce);
    for (int m = 0; m < m_count; ++m) tau[k].push_back(p.delay_s - array.positions()[m].dot(u) / kSpeedOfLight);
  }

  // Clean channel, then noise scaled to the mean element power. For every
  // path and antenna, exp(-j 2 pi f_n tau) is advanced from tone to tone by
  // exp(-j 2 pi df tau)^(k_n - k_{n-1}): one sincos per path and antenna
  // instead of one per tone (the drift over <= 256 steps is ~1e-13). Phases
  // are reduced to one cycle in double before the sincos (f tau ~ 100).
  const size_t path_count = paths.paths.size();
  auto unit = [](double cycles) { return std::polar(1.0, -2.0 * kPi * (cycles - std::floor(cycles))); };
  std::vector<std::complex<double>> phasor(path_count * m_count), step(path_count * m_count);
  const double f0 = fc_ + subcarriers_.front() * csi::kSubcarrierSpacingHz;
  for (size_t k = 0; k < path_count; ++k) {
    for (int m = 0; m < m_count; ++m) {
      const double t = tau[k][static_cast<size_t>(m)];
      phasor[k * m_count + m] = unit(f0 * t);
      step[k * m_count + m] = unit(csi::kSubcarrierSpacingHz * t);
    }
  }
  std::vector<std::complex<double>> x(static_cast<size_t>(n_count) * m_count * s_count);
  double power = 0.0;
  for (int n = 0; n < n_count; ++n) {
    const int k_index = subcarriers_[static_cast<size_t>(n)];
    if (n > 0) {
      for (int gap = k_index - subcarriers_[static_cast<size_t>(n) - 1]; gap > 0; --gap) {
        for (size_t i = 0; i < phasor.size(); ++i) phasor[i] *= step[i];
      }
    }
    // psi_n: common phase plus STO slope, shared by all antennas.
    std::complex<double> common = std::polar(1.0, -(phi0 + 2.0 * kPi * k_index * csi::kSubcarrierSpacingHz * sto));
    if (impairments_.nexmon_subband_flip && csi::IsNexmonFlippedSubcarrier(radio_.bandwidth, k_index)) {
      common = -common;
    }
    for (int m = 0; m < m_count; ++m) {
      const std::complex<double> hw =
          impairments_.antenna_gain.empty() ? 1.0 : impairments_.antenna_gain[static_cast<size_t>(m)];
      for (int s = 0; s < s_count; ++s) {
        std::complex<double> v(0.0, 0.0);
        for (size_t k = 0; k < path_count; ++k) {
          const Path& p = paths.paths[k];
          std::complex<double> term = p.gain * phasor[k * m_count + m];
          if (!p.stream_gain.empty()) term *= p.stream_gain[static_cast<size_t>(s) % p.stream_gain.size()];
          v += term;
        }
        v *= hw * common;
        x[(static_cast<size_t>(n) * m_count + m) * s_count + s] = v;
        power += std::norm(v);
      }
    }
  }
  power /= static_cast<double>(x.size());
  if (std::isfinite(snr_db) && snr_db < 300.0 && power > 0.0) {
    const double sigma = std::sqrt(power / std::pow(10.0, snr_db / 10.0) / 2.0);
    std::normal_distribution<double> noise(0.0, sigma);
    for (auto& v : x) v += std::complex<double>(noise(rng), noise(rng));
  }

  csi::CsiPacket pkt;
  pkt.t_ns = t_ns;
  pkt.transmitter = radio_.transmitter;
  pkt.channel = radio_.channel;
  pkt.bandwidth = radio_.bandwidth;
  pkt.num_rx = m_count;
  pkt.num_tx = s_count;
  if (radio_.fill_subcarrier_list) pkt.subcarriers = subcarriers_;
  pkt.h.resize(x.size());
  for (size_t i = 0; i < x.size(); ++i) pkt.h[i] = std::complex<float>(x[i]);
  pkt.rssi_dbm = paths.PowerDbm();
  if (impairments_.rssi_sigma_db > 0.0) {
    std::normal_distribution<double> jitter(0.0, impairments_.rssi_sigma_db);
    pkt.rssi_dbm += jitter(rng);
  }
  return pkt;
}

std::vector<std::complex<double>> RandomAntennaGains(int num_antennas, double max_phase_rad,
                                                     std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-max_phase_rad, max_phase_rad);
  std::vector<std::complex<double>> g;
  for (int m = 0; m < num_antennas; ++m) g.push_back(std::polar(1.0, u(rng)));
  return g;
}

PathSet TranslatePaths(const PathSet& paths, const Eigen::Vector3d& d) {
  PathSet out = paths;
  for (Path& p : out.paths) {
    const double ce = std::cos(p.elevation_rad);
    const Eigen::Vector3d u(std::cos(p.azimuth_rad) * ce, std::sin(p.azimuth_rad) * ce,
                            std::sin(p.elevation_rad));
    // Moving towards where the wave comes from shortens its path.
    const double shift = -u.dot(d) / kSpeedOfLight;
    p.delay_s += shift;
    for (double& t : p.antenna_delay_s) t += shift;
  }
  return out;
}

}  // namespace viwid::sim
