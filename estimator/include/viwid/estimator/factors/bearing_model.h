// The azimuth measurement model shared by BearingFactor and FixedRayFactor.
//
// An array at world pose (R_wa, t_wa) sees an AP at world position x in the
// direction p = R_waᵀ (x − t_wa) (array frame). The bearing is the azimuth of
// p's projection onto the array's x-y plane, counter-clockwise from +x:
//   h = atan2(p_y, p_x) ∈ (−π, π].
// Elevation is not measured, so AP height enters only through the tilt of
// the array (hence the AP height prior).
//
// A constant per-AP bias b of the array's reports (DESIGN §6: 3–7°) can be
// estimated: the measurement is then z − b.
//
// Residual: e = wrap(h − z) ∈ (−π, π] (wrapping by ±2π has derivative 1, so
// the Jacobian is that of h), whitened by σ. Derivative of h: with
// ρ² = p_x² + p_y², ∂h/∂p = [−p_y, p_x, 0]/ρ², chained by autodiff.
//
// Linear arrays cannot tell z from π − z (front/back mirror about the array's
// y axis). For such a measurement the residual is a max-mixture of the two
// hypotheses: e = argmin_{z' ∈ {z, π−z}} |wrap(h − z')|, re-decided at every
// evaluation, so the branch follows the estimate. The selection is piecewise
// constant, so the Jacobian within a branch is exact.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace viwid::est {

// Wraps an angle (a few turns at most) to (−π, π]; for Jets only the
// value decides, the derivative passes unchanged.
template <typename T>
T WrapResidual(T d) {
  const double kPi = M_PI;
  while (d > T(kPi)) d -= T(2.0 * kPi);
  while (d <= T(-kPi)) d += T(2.0 * kPi);
  return d;
}

// Azimuth residual (not whitened) of a predicted azimuth h against the
// measured z, with the max-mixture over {z, π − z} when ambiguous. z may
// carry a bias correction (z − b, b a parameter), hence templated; |z| ≤ 2π.
template <typename T, typename Z>
T AzimuthResidual(const T& h, const Z& z, bool ambiguous) {
  using std::abs;
  const T r1 = WrapResidual(T(h - z));
  if (!ambiguous) return r1;
  const T r2 = WrapResidual(T(h - (T(M_PI) - z)));
  return abs(r2) < abs(r1) ? r2 : r1;
}

// Predicted azimuth of x_world for an array at world pose (R_wa, t_wa).
template <typename T>
T PredictAzimuth(const Eigen::Quaternion<T>& q_wa, const Eigen::Matrix<T, 3, 1>& t_wa,
                 const Eigen::Matrix<T, 3, 1>& x_world) {
  using std::atan2;
  const Eigen::Matrix<T, 3, 1> p = q_wa.conjugate() * (x_world - t_wa);
  return atan2(p.y(), p.x());
}

}  // namespace viwid::est
