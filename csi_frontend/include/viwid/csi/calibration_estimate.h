// Estimating the receive-chain correction from packets whose true bearing is
// known (recorded beside a known AP). This is what `viwid calibrate` calls.
//
// Model: X_measured[m, n] = h[m, n] * X_true[m, n]. For one known bearing the
// principal eigenvector U of R = sum x x^H over a group of packets is, up to
// a complex scale, diag(h) a(theta_true); so c_m = a_m(theta) / U_m is the
// correction 1/h up to one complex factor. Each group's c is normalized to
// c_0 = 1 (phase reference antenna 0) and the groups are averaged weighted by
// their quality lambda1/sum(lambda); the result is scaled to mean |c| = 1.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "viwid/csi/array_geometry.h"
#include "viwid/csi/calibration.h"
#include "viwid/csi/types.h"

namespace viwid::csi {

struct CalibrationSample {
  CsiPacket packet;
  double true_azimuth_rad = 0.0;  // direction towards the transmitter, array frame
};

struct CalibrationEstimateOptions {
  bool per_subcarrier = false;        // one gain per antenna x subcarrier
  // Per-subcarrier mode: each subcarrier's covariance is pooled with this
  // many table neighbours on each side (multipath decorrelates across
  // frequency; receive-chain responses vary slowly).
  int subcarrier_pooling = 8;
  // Consecutive samples of one transmitter whose true bearings agree within
  // this tolerance are pooled into one covariance (averages out multipath).
  double group_tolerance_rad = 0.5 * kPi / 180.0;
  int max_group_packets = 50;
  bool nexmon_subband_fix = false;    // only matters for per-subcarrier mode
};

struct CalibrationEstimate {
  std::optional<Calibration> calibration;
  std::string error;                  // why nothing was estimated
  int packets_used = 0;
  int packets_rejected = 0;           // failed the input checks
  int groups = 0;
  // RMS over groups and antennas of the phase deviation of each group's
  // correction from the result, radians: the spread of the estimate.
  double phase_spread_rad = 0.0;
};

CalibrationEstimate EstimateCalibration(const ArrayGeometry& array,
                                        const std::vector<CalibrationSample>& samples,
                                        const CalibrationEstimateOptions& options = {});

}  // namespace viwid::csi
