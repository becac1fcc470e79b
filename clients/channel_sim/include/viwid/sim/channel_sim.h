// Synthetic multipath CSI for tests, benchmarks and the scenario simulator.
//
// Every packet is synthesized from per-antenna path DELAYS, never from the
// frontend's steering formula: path k reaches antenna m after tau_{k,m} and
//   X[m, n] = g_m * sum_k a_k exp(-j 2 pi f_n tau_{k,m}) * exp(-j psi_n) + noise,
// with f_n = f_c + k_n * 312.5 kHz (per-subcarrier wavelength), g_m the
// hardware gain of antenna m (the thing calibration removes) and
// psi_n = phi0 + 2 pi k_n 312.5 kHz * t_sto the per-packet common phase and
// sampling-time-offset slope. Plane-wave paths get
//   tau_{k,m} = tau_k - (x_m cos(az) + y_m sin(az)) cos(el) / c
// (an antenna displaced towards the source receives the wave earlier);
// geometric paths carry exact spherical per-antenna delays |source - antenna|/c.
#pragma once

#include <complex>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "viwid/csi/array_geometry.h"
#include "viwid/csi/types.h"

namespace viwid::sim {

// One propagation path.
struct Path {
  std::complex<double> gain{1.0, 0.0};  // amplitude at the array origin, sqrt(mW)
  double delay_s = 0.0;                 // propagation delay to the array origin
  double azimuth_rad = 0.0;             // arrival direction in the array frame (towards the source)
  double elevation_rad = 0.0;           // above the array plane
  // Exact per-antenna delays (M entries). Empty: plane wave from the fields above.
  std::vector<double> antenna_delay_s;
  // Optional extra complex factor per tx stream (S entries); empty: 1 for all.
  std::vector<std::complex<double>> stream_gain;
  bool direct = false;                  // the line-of-sight path
};

struct PathSet {
  std::vector<Path> paths;
  // Index of the direct path, -1 if none.
  int DirectIndex() const;
  // Total received power, dBm (incoherent sum of |gain|^2).
  double PowerDbm() const;
};

// Radio parameters of the synthesized packets.
struct RadioConfig {
  int channel = 42;                                 // 5210 MHz
  csi::Bandwidth bandwidth = csi::Bandwidth::k80MHz;
  int num_tx = 1;
  std::string transmitter = "02:00:00:00:00:01";
  bool full_fft = false;  // all FFT bins instead of the data tones
  bool fill_subcarrier_list = true;  // false: leave CsiPacket.subcarriers empty
};

// Receiver impairments.
struct Impairments {
  bool random_common_phase = true;   // phi0 uniform in [0, 2 pi) per packet
  double max_sto_s = 100e-9;         // t_sto uniform in [-max, max] per packet
  std::vector<std::complex<double>> antenna_gain;  // g_m (M entries); empty: all 1
  bool nexmon_subband_flip = false;  // flip k < -64 at 80 MHz, as nexmon reports it
  double rssi_sigma_db = 0.0;        // Gaussian jitter of the reported RSSI
};

class ChannelSimulator {
 public:
  ChannelSimulator(RadioConfig radio, Impairments impairments);

  // One packet through `array` at time t_ns. snr_db: ratio of the mean
  // per-element signal power to the per-element complex Gaussian noise
  // power; +inf (or >= 300) for noise-free. The reported RSSI is
  // paths.PowerDbm() (+ jitter). Paths' antenna_delay_s, if set, must have
  // array.num_antennas() entries.
  csi::CsiPacket Packet(const csi::ArrayGeometry& array, const PathSet& paths, double snr_db,
                        int64_t t_ns, std::mt19937_64& rng) const;

  const RadioConfig& radio() const { return radio_; }
  const Impairments& impairments() const { return impairments_; }
  double center_frequency_hz() const { return fc_; }
  const std::vector<int>& subcarriers() const { return subcarriers_; }

 private:
  RadioConfig radio_;
  Impairments impairments_;
  double fc_ = 0.0;
  std::vector<int> subcarriers_;
};

// Random hardware phase offsets, uniform in [-max, max], unit modulus.
std::vector<std::complex<double>> RandomAntennaGains(int num_antennas, double max_phase_rad,
                                                     std::mt19937_64& rng);

// ---- Statistical multipath -------------------------------------------------

struct MultipathOptions {
  int min_reflections = 3;
  int max_reflections = 6;
  double direct_power_dbm = -50.0;
  double direct_delay_s = 20e-9;            // ~6 m
  // Reflection amplitude relative to the direct path (LOS), uniform.
  double min_rel_amplitude = 0.2;
  double max_rel_amplitude = 0.7;
  // Excess delay of reflections over the direct path, uniform.
  double min_excess_delay_s = 5e-9;
  double max_excess_delay_s = 60e-9;
  // Reflections arrive at least this far (azimuth) from the direct path.
  double min_separation_rad = 20.0 * csi::kPi / 180.0;
  // NLOS: the direct path's amplitude is multiplied by this (0 = removed).
  bool nlos = false;
  double nlos_direct_factor = 0.1;
};

// A direct path from direct_azimuth_rad plus 3..6 reflections with their own
// delays, azimuths and complex gains (random phases).
PathSet RandomMultipath(double direct_azimuth_rad, const MultipathOptions& options,
                        std::mt19937_64& rng);

// The same paths seen after the array moved by `displacement` (array frame,
// metres) without rotating: plane-wave delays change by -(u . d)/c with u the
// arrival direction, so paths from different directions change their
// relative phases (what PCAB's window averages over). Per-antenna delays
// shift the same way.
PathSet TranslatePaths(const PathSet& paths, const Eigen::Vector3d& displacement);

// ---- Geometric mode (image sources) ----------------------------------------

// An infinite reflecting plane (a wall, floor or ceiling).
struct Reflector {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // need not be unit
  double amplitude = 0.5;   // |reflection coefficient|; the phase is pi
};

// A vertical wall segment (floor to ceiling) that attenuates any path leg
// crossing it (in the xy plane).
struct Obstacle {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::UnitX();
  double amplitude = 0.1;   // transmission amplitude factor
};

struct Scene {
  std::vector<Reflector> reflectors;
  std::vector<Obstacle> obstacles;
  double tx_power_dbm = 20.0;
  bool second_order = false;  // also two-bounce image sources
};

// Six planes of an axis-aligned box room (4 walls, floor z0, ceiling z1).
std::vector<Reflector> BoxRoom(double x0, double y0, double x1, double y1, double z0, double z1,
                               double wall_amplitude = 0.5, double floor_amplitude = 0.3);

// Paths from a point source to the array at world_T_array: the direct path
// and one (optionally two) bounce image-source paths, with free-space
// amplitude sqrt(P_tx) lambda / (4 pi d), reflection and obstacle factors,
// exact per-antenna delays |image - antenna| / c, and the true arrival
// azimuth/elevation in the array frame. The direct path is flagged direct
// even when an obstacle attenuates it.
PathSet GeometricPaths(const csi::ArrayGeometry& array, const Eigen::Isometry3d& world_T_array,
                       const Eigen::Vector3d& source, const Scene& scene,
                       double center_frequency_hz);

// True azimuth of `source` in the array frame.
double TrueAzimuth(const Eigen::Isometry3d& world_T_array, const Eigen::Vector3d& source);

}  // namespace viwid::sim
