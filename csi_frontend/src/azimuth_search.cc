#include "viwid/csi/azimuth_search.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace viwid::csi {

AzimuthSearch::AzimuthSearch(const ArrayGeometry& array, double grid_step_rad, double tolerance_rad)
    : array_(array), step_(grid_step_rad), tolerance_(tolerance_rad) {
  // The grid holds one steering vector per cell: refuse steps that would make
  // it empty, infinite or enormous (the config checker gives the user-facing
  // message; this guards direct library use).
  if (!IsValidGridStep(grid_step_rad)) {
    throw std::invalid_argument("AzimuthSearch: grid step must be in [1e-4, 0.5] rad");
  }
  const double c = array.search_center_rad(), hw = array.search_half_width_rad();
  full_circle_ = hw >= kPi - 1e-12;
  lo_ = c - hw;
  hi_ = c + hw;
  // Full circle: G cells covering 2 pi exactly (no duplicate end point).
  // Half plane: both ends included.
  const int cells = std::max(4, static_cast<int>(std::ceil(2.0 * hw / step_ - 1e-9)));
  step_ = 2.0 * hw / cells;
  const int g_count = full_circle_ ? cells : cells + 1;
  for (int g = 0; g < g_count; ++g) grid_.push_back(lo_ + g * step_);
  positions_.resize(2, array.num_antennas());
  for (int m = 0; m < array.num_antennas(); ++m) positions_.col(m) = array.positions()[m];
}

void AzimuthSearch::EnsureWavelength(double wavelength_m) {
  if (steering_.size() != 0 &&
      std::abs(wavelength_m - cached_wavelength_) <= 1e-12 * wavelength_m) {
    return;
  }
  steering_ = array_.SteeringMatrix(grid_, wavelength_m);
  const Eigen::Index m = steering_.rows();
  steering_split_.resize(steering_.cols(), 2 * m);
  steering_split_.leftCols(m) = steering_.real().transpose().cast<float>();
  steering_split_.rightCols(m) = steering_.imag().transpose().cast<float>();
  cached_wavelength_ = wavelength_m;
}

const Eigen::MatrixXcd& AzimuthSearch::GridSteering(double wavelength_m) {
  EnsureWavelength(wavelength_m);
  return steering_;
}

namespace {

// Four antennas: s_g += (sum_k S[g,k] u_k)^2 + (sum_k S[g,k] v_k)^2 with the
// 8 coefficients fixed, one fused loop over g that the compiler vectorizes
// (about 3x faster than eight separate axpy passes).
void AddScores4(const Eigen::MatrixXf& s, const float* u, const float* v, float* out) {
  const Eigen::Index g_count = s.rows();
  const float* c[8];
  for (int k = 0; k < 8; ++k) c[k] = s.col(k).data();
  for (Eigen::Index g = 0; g < g_count; ++g) {
    float re = 0.0f, im = 0.0f;
    for (int k = 0; k < 8; ++k) {
      re += c[k][g] * u[k];
      im += c[k][g] * v[k];
    }
    out[g] += re * re + im * im;
  }
}

}  // namespace

const Eigen::VectorXf& AzimuthSearch::GridScores(const Eigen::MatrixXcd& w, double wavelength_m) {
  EnsureWavelength(wavelength_m);
  // A^H W = (Br - j Bi)(Wr + j Wi) with B = A^T, i.e. one real product
  //   [Br Bi] [Wr  Wi; Wi  -Wr] = [Re(A^H W)  Im(A^H W)],
  // which Eigen vectorizes far better than the complex row-vector product.
  // Each output column is a sum of 2M scaled grid columns (vectorized axpys
  // over G; measured faster than Eigen's GEMM/GEMV for inner size 2M = 8).
  const Eigen::Index m = w.rows(), p = w.cols(), g = steering_split_.rows();
  column_.resize(g);
  power_.setZero(g);
  if (m == 4) {
    for (Eigen::Index j = 0; j < p; ++j) {
      float u[8], v[8];  // [wr; wi] and [wi; -wr]
      for (int k = 0; k < 4; ++k) {
        u[k] = static_cast<float>(w(k, j).real());
        u[4 + k] = static_cast<float>(w(k, j).imag());
        v[k] = u[4 + k];
        v[4 + k] = -u[k];
      }
      AddScores4(steering_split_, u, v, power_.data());
    }
    return power_;
  }
  for (Eigen::Index j = 0; j < p; ++j) {
    const Eigen::VectorXf wr = w.col(j).real().cast<float>(), wi = w.col(j).imag().cast<float>();
    for (int part = 0; part < 2; ++part) {
      // part 0: Re(a^H w) = Br wr + Bi wi; part 1: Im(a^H w) = Br wi - Bi wr.
      const Eigen::VectorXf& top = part == 0 ? wr : wi;
      const float sign = part == 0 ? 1.0f : -1.0f;
      const Eigen::VectorXf& bottom = part == 0 ? wi : wr;
      column_.noalias() = steering_split_.col(0) * top(0);
      for (Eigen::Index k = 1; k < m; ++k) column_.noalias() += steering_split_.col(k) * top(k);
      for (Eigen::Index k = 0; k < m; ++k) {
        column_.noalias() += steering_split_.col(m + k) * (sign * bottom(k));
      }
      power_.array() += column_.array().square();
    }
  }
  return power_;
}

void AzimuthSearch::AddColumnPowers(const Eigen::MatrixXcd& w, double wavelength_m,
                                    Eigen::MatrixXf* power) {
  EnsureWavelength(wavelength_m);
  const Eigen::Index m = w.rows(), t = w.cols(), g = steering_split_.rows();
  if (power->rows() != g || power->cols() != t) power->setZero(g, t);
  w_split_.resize(2 * m, 2 * t);
  w_split_.topLeftCorner(m, t) = w.real().cast<float>();
  w_split_.bottomLeftCorner(m, t) = w.imag().cast<float>();
  w_split_.topRightCorner(m, t) = w.imag().cast<float>();
  w_split_.bottomRightCorner(m, t) = -w.real().cast<float>();
  product_.noalias() = steering_split_ * w_split_;  // [Re(A^H W), Im(A^H W)]
  power->array() += product_.leftCols(t).array().square() + product_.rightCols(t).array().square();
}

double AzimuthSearch::Score(const Eigen::MatrixXcd& w, double wavelength_m,
                            double azimuth_rad) const {
  const double k = 2.0 * kPi / wavelength_m;
  const Eigen::Vector2d u(std::cos(azimuth_rad), std::sin(azimuth_rad));
  const Eigen::VectorXd phase = k * (positions_.transpose() * u);
  Eigen::VectorXcd a(phase.size());
  for (Eigen::Index m = 0; m < phase.size(); ++m) a(m) = std::polar(1.0, phase(m));
  return (w.adjoint() * a).squaredNorm();
}

bool AzimuthSearch::NewtonStep(const Eigen::MatrixXcd& w, double wavelength_m, double theta,
                               double* next) const {
  const double k = 2.0 * kPi / wavelength_m;
  const double c = std::cos(theta), s = std::sin(theta);
  const Eigen::Index m_count = positions_.cols();
  Eigen::VectorXcd a(m_count), a1(m_count), a2(m_count);
  for (Eigen::Index m = 0; m < m_count; ++m) {
    const double x = positions_(0, m), y = positions_(1, m);
    const double p = -x * s + y * c, q = -x * c - y * s;
    a(m) = std::polar(1.0, k * (x * c + y * s));
    a1(m) = std::complex<double>(0.0, k * p) * a(m);
    a2(m) = std::complex<double>(-k * k * p * p, k * q) * a(m);
  }
  const Eigen::VectorXcd z = w.adjoint() * a, z1 = w.adjoint() * a1, z2 = w.adjoint() * a2;
  const double d1 = 2.0 * z.dot(z1).real();  // dot() conjugates its first argument
  const double d2 = 2.0 * (z1.squaredNorm() + z.dot(z2).real());
  if (!(d2 < 0.0)) return false;
  *next = theta - d1 / d2;
  return true;
}

double AzimuthSearch::GoldenRefine(const Eigen::MatrixXcd& w, double wavelength_m, double center,
                                   double* score) const {
  double a = center - step_, b = center + step_;
  if (!full_circle_) {
    a = std::max(a, lo_);
    b = std::min(b, hi_);
  }
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - r * (b - a), x2 = a + r * (b - a);
  double f1 = Score(w, wavelength_m, x1), f2 = Score(w, wavelength_m, x2);
  while (b - a > tolerance_) {
    if (f1 < f2) {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + r * (b - a);
      f2 = Score(w, wavelength_m, x2);
    } else {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - r * (b - a);
      f1 = Score(w, wavelength_m, x1);
    }
  }
  double best = 0.5 * (a + b);
  double best_score = Score(w, wavelength_m, best);
  const double center_score = Score(w, wavelength_m, center);
  if (center_score > best_score) {  // never worse than where we started
    best = center;
    best_score = center_score;
  }
  if (score) *score = best_score;
  return WrapAngle(best);
}

namespace {

// Vertex offset (in units of h) of the parabola through (-h, a), (0, b),
// (h, c); false unless it is concave with the vertex inside [-h, h].
bool ParabolaVertex(double a, double b, double c, double* offset) {
  const double den = a - 2.0 * b + c;
  if (!(den < 0.0)) return false;
  *offset = 0.5 * (a - c) / den;
  return std::abs(*offset) <= 1.0;
}

}  // namespace

double AzimuthSearch::Refine(const Eigen::MatrixXcd& w, double wavelength_m, int g,
                             const Eigen::Ref<const Eigen::VectorXf>& grid_scores,
                             double* score) const {
  const int count = static_cast<int>(grid_.size());
  const double center = grid_[static_cast<size_t>(g)];
  int below = g - 1, above = g + 1;
  if (full_circle_) {
    below = (below + count) % count;
    above = above % count;
  } else if (below < 0 || above >= count) {
    return GoldenRefine(w, wavelength_m, center, score);  // at a range end
  }
  double offset = 0.0;
  if (!ParabolaVertex(grid_scores(below), grid_scores(g), grid_scores(above), &offset)) {
    return GoldenRefine(w, wavelength_m, center, score);
  }
  const double first = center + offset * step_;
  double best = first;
  if (!NewtonStep(w, wavelength_m, first, &best) || std::abs(best - first) > 0.5 * step_ ||
      (!full_circle_ && (best < lo_ || best > hi_))) {
    return GoldenRefine(w, wavelength_m, center, score);
  }
  if (score) *score = Score(w, wavelength_m, best);
  return WrapAngle(best);
}

double AzimuthSearch::Maximize(const Eigen::MatrixXcd& w, double wavelength_m, double* score) {
  const Eigen::VectorXf& s = GridScores(w, wavelength_m);
  // The maximum by a vectorized reduction, then its first index (Eigen's
  // maxCoeff(&index) is a scalar visitor).
  const float top = s.maxCoeff();
  Eigen::Index best = 0;
  while (best + 1 < s.size() && s(best) != top) ++best;
  return Refine(w, wavelength_m, static_cast<int>(best), s, score);
}

}  // namespace viwid::csi
