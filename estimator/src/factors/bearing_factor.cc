#include "viwid/estimator/factors/bearing_factor.h"

#include <ceres/autodiff_cost_function.h>

#include "viwid/estimator/factors/bearing_model.h"

namespace viwid::est {
namespace {

struct BearingFunctor {
  explicit BearingFunctor(const BearingConstants& c)
      : q_ka(Eigen::Quaterniond(c.k_T_array.rotation()).normalized()),
        t_ka(c.k_T_array.translation()),
        z(c.azimuth_rad),
        inv_sigma(1.0 / c.sigma_rad),
        ambiguous(c.ambiguous) {}

  template <typename T>
  T Residual(const T* pose, const T* ap, const T& bias) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Vec3> t_k(pose);
    const Eigen::Map<const Eigen::Quaternion<T>> q_k(pose + 3);
    const Eigen::Map<const Vec3> x(ap);
    const Eigen::Quaternion<T> q_wa = q_k * q_ka.cast<T>();
    const Vec3 t_wa = t_k + q_k * t_ka.cast<T>();
    const T h = PredictReport(q_wa, t_wa, Vec3(x), ambiguous);
    return AzimuthResidual(h, T(T(z) - bias), ambiguous) * T(inv_sigma);
  }

  template <typename T>
  bool operator()(const T* pose, const T* ap, T* residual) const {
    residual[0] = Residual(pose, ap, T(0.0));
    return true;
  }

  Eigen::Quaterniond q_ka;
  Eigen::Vector3d t_ka;
  double z;
  double inv_sigma;
  bool ambiguous;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

struct BiasedBearingFunctor {
  explicit BiasedBearingFunctor(const BearingConstants& c) : base(c) {}
  template <typename T>
  bool operator()(const T* pose, const T* ap, const T* bias, T* residual) const {
    residual[0] = base.Residual(pose, ap, bias[0]);
    return true;
  }
  BearingFunctor base;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

}  // namespace

ceres::CostFunction* BearingFactor::Create(const BearingConstants& c) {
  return new ceres::AutoDiffCostFunction<BearingFunctor, 1, 7, 3>(new BearingFunctor(c));
}

ceres::CostFunction* BearingFactor::CreateWithBias(const BearingConstants& c) {
  return new ceres::AutoDiffCostFunction<BiasedBearingFunctor, 1, 7, 3, 1>(
      new BiasedBearingFunctor(c));
}

double PredictBearing(const Eigen::Isometry3d& world_T_array, const Eigen::Vector3d& ap,
                      bool ambiguous) {
  const Eigen::Quaterniond q(world_T_array.rotation());
  const Eigen::Vector3d t = world_T_array.translation();
  return PredictReport(q, t, ap, ambiguous);
}

double BearingResidual(const Eigen::Isometry3d& world_T_array, const Eigen::Vector3d& ap,
                       double azimuth_rad, bool ambiguous) {
  return AzimuthResidual(PredictBearing(world_T_array, ap, ambiguous), azimuth_rad, ambiguous);
}

}  // namespace viwid::est
