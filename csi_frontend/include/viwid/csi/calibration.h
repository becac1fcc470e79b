// Per-antenna (optionally per-subcarrier) complex correction of the receive
// chain: X_corrected[m, k] = c[m, k] * X[m, k] (DESIGN §4). The file format is
// documented in docs/csi_frontend.md and in calibration.cc.
#pragma once

#include <complex>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace viwid::csi {

class Calibration {
 public:
  // All gains 1.
  static Calibration Identity(int num_antennas);
  // One gain per antenna, applied to every subcarrier.
  static Calibration PerAntenna(const std::vector<std::complex<double>>& gains);
  // gains: M x K for the ascending subcarrier indices `subcarriers` (K >= 1).
  // A packet's subcarrier missing from the table uses the nearest listed one.
  static std::optional<Calibration> PerSubcarrier(std::vector<int> subcarriers,
                                                  const Eigen::MatrixXcd& gains,
                                                  std::string* error = nullptr);

  int num_antennas() const { return static_cast<int>(gains_.rows()); }
  bool per_subcarrier() const { return !subcarriers_.empty(); }
  // Per-antenna mode: M x 1. Per-subcarrier mode: M x K.
  const Eigen::MatrixXcd& gains() const { return gains_; }
  const std::vector<int>& subcarriers() const { return subcarriers_; }
  // Column of the table used for subcarrier k (0 in per-antenna mode).
  int ColumnFor(int k) const;
  std::complex<double> Gain(int antenna, int k) const { return gains_(antenna, ColumnFor(k)); }

 private:
  Calibration() = default;
  std::vector<int> subcarriers_;  // empty: per antenna
  Eigen::MatrixXcd gains_;
};

// Parse / load a calibration file. On failure `calibration` is empty and
// `error` says what and where ("<source>:<line>: ...").
struct CalibrationLoad {
  std::optional<Calibration> calibration;
  std::string error;
};
CalibrationLoad ParseCalibration(std::istream& in, const std::string& source_name);
CalibrationLoad LoadCalibration(const std::string& path);

// The file text of a calibration (round-trips through ParseCalibration).
std::string FormatCalibration(const Calibration& cal);
// Writes atomically (temporary file + rename). false + *error on failure.
bool SaveCalibration(const Calibration& cal, const std::string& path, std::string* error);

}  // namespace viwid::csi
