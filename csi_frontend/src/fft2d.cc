#include "viwid/csi/fft2d.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include <fftw3.h>

#include "viwid/csi/pcab.h"
#include "viwid/csi/subcarriers.h"

namespace viwid::csi {
namespace {

// FFTW's planner is not thread-safe; executing a plan is.
std::mutex& PlannerMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

struct Fft2dEstimator::Plan {
  int fft_size = 0;  // F (bins, including zero-padding)
  int howmany = 0;   // antennas
  fftw_complex* in = nullptr;
  fftw_complex* out = nullptr;
  fftw_plan plan = nullptr;
  std::vector<int> bins;     // selected delay bins, ascending delay
  std::vector<double> delay; // their delays, s

  ~Plan() {
    std::lock_guard<std::mutex> lock(PlannerMutex());
    if (plan) fftw_destroy_plan(plan);
    if (in) fftw_free(in);
    if (out) fftw_free(out);
  }
};

Fft2dEstimator::Fft2dEstimator(const ArrayGeometry& array, const EstimatorOptions& options)
    : search_(array, options.grid_step_rad, options.refine_tolerance_rad),
      options_(options),
      num_antennas_(array.num_antennas()) {}

Fft2dEstimator::~Fft2dEstimator() = default;

Fft2dEstimator::Plan& Fft2dEstimator::PlanFor(int fft_size) {
  if (plan_ && plan_->fft_size == fft_size) return *plan_;
  auto p = std::make_unique<Plan>();
  p->fft_size = fft_size;
  p->howmany = num_antennas_;
  const size_t total = static_cast<size_t>(fft_size) * static_cast<size_t>(num_antennas_);
  {
    std::lock_guard<std::mutex> lock(PlannerMutex());
    p->in = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * total));
    p->out = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * total));
    int n = fft_size;
    // One backward (exp(+j)) transform per antenna, antennas contiguous.
    p->plan = fftw_plan_many_dft(1, &n, num_antennas_, p->in, nullptr, 1, fft_size, p->out,
                                 nullptr, 1, fft_size, FFTW_BACKWARD, FFTW_ESTIMATE);
  }
  // Bin t holds delay t / (F df) (t < F/2) or (t - F) / (F df): list the
  // scanned bins in ascending delay.
  const double bin_s = 1.0 / (fft_size * kSubcarrierSpacingHz);
  for (int i = -fft_size / 2; i < fft_size / 2; ++i) {
    const double tau = i * bin_s;
    if (options_.fft2d_max_delay_s > 0.0 && std::abs(tau) > options_.fft2d_max_delay_s) continue;
    p->bins.push_back((i + fft_size) % fft_size);
    p->delay.push_back(tau);
  }
  plan_ = std::move(p);
  return *plan_;
}

void Fft2dEstimator::DelayProfile(const CsiMatrix& x, int stream, Plan& plan,
                                  Eigen::MatrixXcd* d) {
  const int n = static_cast<int>(x.subcarriers.size());
  const int f = plan.fft_size;
  const auto block = x.h.middleCols(static_cast<Eigen::Index>(stream) * n, n);
  // Sanitization: common slope from adjacent tones (shared by all antennas).
  std::complex<double> lag(0.0, 0.0);
  for (int j = 0; j + 1 < n; ++j) {
    if (x.subcarriers[j + 1] - x.subcarriers[j] != 1) continue;
    lag += (block.col(j + 1).cast<std::complex<double>>().array() *
            block.col(j).cast<std::complex<double>>().conjugate().array()).sum();
  }
  const double slope = std::arg(lag);  // radians per subcarrier index
  Eigen::Map<Eigen::MatrixXcd> in(reinterpret_cast<std::complex<double>*>(plan.in), f,
                                  num_antennas_);
  in.setZero();
  // exp(-j slope k) by recurrence along the ascending tones (one sincos per
  // packet instead of one per tone; the drift over <= 256 steps is ~1e-14).
  const std::complex<double> step = std::polar(1.0, -slope);
  std::complex<double> rot = std::polar(1.0, -slope * x.subcarriers[0]);
  for (int j = 0; j < n; ++j) {
    const int k = x.subcarriers[j];
    if (j > 0) {
      for (int gap = k - x.subcarriers[j - 1]; gap > 0; --gap) rot *= step;
    }
    in.row(((k % f) + f) % f) = (block.col(j).cast<std::complex<double>>() * rot).transpose();
  }
  fftw_execute(plan.plan);
  const Eigen::Map<const Eigen::MatrixXcd> out(reinterpret_cast<std::complex<double>*>(plan.out),
                                               f, num_antennas_);
  d->resize(num_antennas_, static_cast<Eigen::Index>(plan.bins.size()));
  for (size_t t = 0; t < plan.bins.size(); ++t) {
    d->col(static_cast<Eigen::Index>(t)) = out.row(plan.bins[t]).transpose();
  }
}

std::optional<BearingEstimate> Fft2dEstimator::Estimate(const WindowView& w) {
  if (!w.csi || w.csi->empty() || !(w.wavelength_m > 0.0)) return std::nullopt;
  const int fft = FftSize(w.csi->front().bandwidth) * std::max(1, options_.fft2d_delay_oversample);
  if (fft <= 0) return std::nullopt;
  Plan& plan = PlanFor(fft);
  const Eigen::Index t_count = static_cast<Eigen::Index>(plan.bins.size());
  power_.setZero(static_cast<Eigen::Index>(search_.grid().size()), t_count);
  size_t used = 0;
  for (const CsiMatrix& x : *w.csi) {
    if (x.bandwidth != w.csi->front().bandwidth) continue;  // the frontend resets on change
    for (int s = 0; s < x.num_tx; ++s) {
      if (profiles_.size() <= used) profiles_.emplace_back();
      DelayProfile(x, s, plan, &profiles_[used]);
      // Angle axis: one product over the whole grid, G x T (real float
      // GEMM, the same split as PCAB's grid: ~3.5x faster than complex
      // double, so the baseline is as efficient as PCAB is).
      search_.AddColumnPowers(profiles_[used], w.wavelength_m, &power_);
      ++used;
    }
  }
  if (used == 0 || !(power_.maxCoeff() > 0.0)) return std::nullopt;
  // Strongest cell, then optionally the earliest strong delay bin.
  const Eigen::RowVectorXf per_delay = power_.colwise().maxCoeff();
  Eigen::Index t_best = 0;
  const float peak = per_delay.maxCoeff(&t_best);
  if (options_.fft2d_peak == Fft2dPeak::kEarliestStrong) {
    const float floor = peak * static_cast<float>(std::pow(10.0, -options_.fft2d_earliest_threshold_db / 10.0));
    for (Eigen::Index t = 0; t < t_best; ++t) {
      const bool local_max = (t == 0 || per_delay(t) >= per_delay(t - 1)) &&
                             per_delay(t) >= per_delay(t + 1);
      if (per_delay(t) >= floor && local_max) {
        t_best = t;
        break;
      }
    }
  }
  Eigen::Index g_best = 0;
  power_.col(t_best).maxCoeff(&g_best);
  // Refinement on sum_p |a^H D_p[:, t*]|^2 = || W^H a ||^2, W = [D_p[:, t*]].
  Eigen::MatrixXcd wcols(num_antennas_, static_cast<Eigen::Index>(used));
  for (size_t i = 0; i < used; ++i) wcols.col(static_cast<Eigen::Index>(i)) = profiles_[i].col(t_best);
  BearingEstimate e;
  e.azimuth_rad = search_.Refine(wcols, w.wavelength_m, static_cast<int>(g_best), power_.col(t_best));
  last_delay_s_ = plan.delay[static_cast<size_t>(t_best)];
  if (w.covariance && eigen_.Compute(*w.covariance, false)) e.quality = EigenQuality(eigen_.values());
  return e;
}

}  // namespace viwid::csi
