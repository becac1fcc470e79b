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
// Linear arrays (front_back_ambiguous bearings; the array's axis along its
// y) measure the phase progression along their axis, which is the cosine of
// the angle between the axis and the 3-D direction: what they report is the
// cone angle h = asin(p_y / |p|) = atan2(p_y, √(p_x² + p_z²)) ∈ [−π/2, π/2],
// not the azimuth of p's projection. For an AP above the array the two
// differ by the elevation: sin h = cos(elevation)·sin(azimuth), so an AP
// 2.5 m above the array at 4 m range and 60° off broadside is reported at
// 47° (measured on the independent campus run, within 6 m of an AP: the
// reports up to 72° nearer broadside than the azimuth, 1–4° off the cone
// angle). The
// PCAB frontend's linear-array search does the same (its steering vector
// has no elevation), and so does any real linear array.
// The AP's height enters the cone angle as a constant (its current value,
// no derivative): linear-array bearings do not move the AP's z. Towards
// end-fire real reports are pulled towards broadside (DESIGN §6), which the
// cone model would read as a higher AP: on the campus run the AP heights
// went 3.5 m off. So the height stays with its prior (or a loaded map), as
// for a square array, whose azimuth does not see it.
//
// Linear arrays cannot tell z from π − z (front/back mirror about the array's
// y axis). For such a measurement the residual is a max-mixture of the two
// hypotheses: e = argmin_{z' ∈ {z, π−z}} |wrap(h − z')|, re-decided at every
// evaluation, so the branch follows the estimate. The selection is piecewise
// constant, so the Jacobian within a branch is exact. With the cone angle
// h ∈ [−π/2, π/2] the branch chosen is the report folded to the front; the
// Smoother folds linear-array reports at intake, so that a bias b acts on
// z − b alike for a report from either half.
#pragma once

#include <cmath>

#include <ceres/jet.h>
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

// v without its derivative (the value as a constant of the Jet).
// A wrapped angle folded to the front half [−π/2, π/2] (z ↦ ±π − z beyond
// it): the one reading of a front/back-ambiguous report. Exact for angles
// already in the front half.
inline double FoldToFront(double z) {
  if (z > M_PI / 2) return M_PI - z;
  if (z < -M_PI / 2) return -M_PI - z;
  return z;
}

inline double ConstantPart(double v) { return v; }
template <typename T, int N>
ceres::Jet<T, N> ConstantPart(const ceres::Jet<T, N>& v) {
  return ceres::Jet<T, N>(v.a);
}

// Predicted azimuth of x_world for an array at world pose (R_wa, t_wa).
template <typename T>
T PredictAzimuth(const Eigen::Quaternion<T>& q_wa, const Eigen::Matrix<T, 3, 1>& t_wa,
                 const Eigen::Matrix<T, 3, 1>& x_world) {
  using std::atan2;
  const Eigen::Matrix<T, 3, 1> p = q_wa.conjugate() * (x_world - t_wa);
  return atan2(p.y(), p.x());
}

// Predicted report of a linear array: the cone angle from broadside, with
// x_world's height as a constant.
template <typename T>
T PredictConeAngle(const Eigen::Quaternion<T>& q_wa, const Eigen::Matrix<T, 3, 1>& t_wa,
                   const Eigen::Matrix<T, 3, 1>& x_world) {
  using std::atan2;
  using std::sqrt;
  const Eigen::Matrix<T, 3, 1> x(x_world.x(), x_world.y(), ConstantPart(x_world.z()));
  const Eigen::Matrix<T, 3, 1> p = q_wa.conjugate() * (x - t_wa);
  // The 1e-12 m² keeps the derivative finite for an AP exactly on the axis.
  return atan2(p.y(), sqrt(p.x() * p.x() + p.z() * p.z() + T(1e-12)));
}

// The report an array of either kind predicts (linear_array: the bearing
// is front_back_ambiguous).
template <typename T>
T PredictReport(const Eigen::Quaternion<T>& q_wa, const Eigen::Matrix<T, 3, 1>& t_wa,
                const Eigen::Matrix<T, 3, 1>& x_world, bool linear_array) {
  return linear_array ? PredictConeAngle(q_wa, t_wa, x_world) : PredictAzimuth(q_wa, t_wa, x_world);
}

}  // namespace viwid::est
