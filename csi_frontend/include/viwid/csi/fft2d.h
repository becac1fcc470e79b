// 2D-FFT beamscan baseline (P2SLAM style), for comparison only.
//
// Per packet and tx stream: remove the common linear phase across
// subcarriers (SpotFi-style sanitization: the slope from the lag-1 product
// sum_m sum_n x[m,n+1] conj(x[m,n]), so delays line up across packets), put
// the tones on their FFT bins (zero elsewhere, optional zero-padding), one
// inverse FFT per antenna (FFTW, plan reused) gives the delay profile
// D[m, t]; the angle axis is one matrix product P = A^H D (A: steering
// vectors of the same 1-degree grid PCAB uses; a real float GEMM, see
// AzimuthSearch::AddColumnPowers). |P|^2 is summed over the
// window's packets and streams; the peak (strongest, or the earliest delay
// within fft2d_earliest_threshold_db of it) picks a delay bin t*, and the
// azimuth is refined like PCAB's on sum_p |a^H D_p[:, t*]|^2.
// Only delay bins with |tau| <= fft2d_max_delay_s are scanned (indoor delay
// spreads are far shorter than the 3.2 us the FFT spans).
#pragma once

#include <complex>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "viwid/csi/azimuth_search.h"
#include "viwid/csi/bearing_estimator.h"
#include "viwid/csi/hermitian_eigen.h"

namespace viwid::csi {

class Fft2dEstimator : public BearingEstimator {
 public:
  Fft2dEstimator(const ArrayGeometry& array, const EstimatorOptions& options);
  ~Fft2dEstimator() override;
  bool needs_csi() const override { return true; }
  std::optional<BearingEstimate> Estimate(const WindowView& w) override;

  // Delay (s) of the last estimate's chosen bin, after sanitization.
  double last_delay_s() const { return last_delay_s_; }

 private:
  struct Plan;
  Plan& PlanFor(int fft_size);
  // Delay profile of one stream of one packet: selected bins, M x T.
  void DelayProfile(const CsiMatrix& x, int stream, Plan& plan, Eigen::MatrixXcd* d);

  AzimuthSearch search_;
  EstimatorOptions options_;
  int num_antennas_;
  std::unique_ptr<Plan> plan_;
  std::vector<Eigen::MatrixXcd> profiles_;  // per packet-stream, reused
  Eigen::MatrixXf power_;                   // G x T, summed |A^H D|^2
  HermitianEigen eigen_;
  double last_delay_s_ = 0.0;
};

}  // namespace viwid::csi
