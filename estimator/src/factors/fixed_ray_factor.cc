#include "viwid/estimator/factors/fixed_ray_factor.h"

#include <ceres/autodiff_cost_function.h>

#include "viwid/estimator/factors/bearing_model.h"

namespace viwid::est {
namespace {

struct FixedRayFunctor {
  explicit FixedRayFunctor(const FixedRay& ray)
      : q_wa(Eigen::Quaterniond(ray.world_T_array.rotation()).normalized()),
        t_wa(ray.world_T_array.translation()),
        z(ray.azimuth_rad),
        inv_sigma(1.0 / ray.sigma_rad),
        ambiguous(ray.ambiguous) {}

  template <typename T>
  T Residual(const T* ap, const T& bias) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Vec3> x(ap);
    const T h = PredictReport(q_wa.cast<T>(), Vec3(t_wa.cast<T>()), Vec3(x), ambiguous);
    return AzimuthResidual(h, T(T(z) - bias), ambiguous) * T(inv_sigma);
  }
  template <typename T>
  bool operator()(const T* ap, T* residual) const {
    residual[0] = Residual(ap, T(0.0));
    return true;
  }

  Eigen::Quaterniond q_wa;
  Eigen::Vector3d t_wa;
  double z;
  double inv_sigma;
  bool ambiguous;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

struct BiasedFixedRayFunctor {
  explicit BiasedFixedRayFunctor(const FixedRay& ray) : base(ray) {}
  template <typename T>
  bool operator()(const T* ap, const T* bias, T* residual) const {
    residual[0] = base.Residual(ap, bias[0]);
    return true;
  }
  FixedRayFunctor base;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

}  // namespace

ceres::CostFunction* FixedRayFactor::Create(const FixedRay& ray) {
  return new ceres::AutoDiffCostFunction<FixedRayFunctor, 1, 3>(new FixedRayFunctor(ray));
}

ceres::CostFunction* FixedRayFactor::CreateWithBias(const FixedRay& ray) {
  return new ceres::AutoDiffCostFunction<BiasedFixedRayFunctor, 1, 3, 1>(
      new BiasedFixedRayFunctor(ray));
}

}  // namespace viwid::est
