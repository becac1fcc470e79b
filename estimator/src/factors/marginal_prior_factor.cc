#include "viwid/estimator/factors/marginal_prior_factor.h"

#include <ceres/jet.h>

#include "viwid/estimator/pose.h"

namespace viwid::est {

MarginalPriorFactor::MarginalPriorFactor(MarginalPrior prior) : prior_(std::move(prior)) {
  set_num_residuals(static_cast<int>(prior_.A.rows()));
  for (size_t i = 0; i < prior_.keys.size(); ++i) {
    mutable_parameter_block_sizes()->push_back(prior_.ambient[i]);
    offsets_.push_back(prior_.TangentOffset(i));
  }
}

ceres::CostFunction* MarginalPriorFactor::Create(const MarginalPrior& prior) {
  if (prior.empty() || prior.A.rows() == 0) return nullptr;
  return new MarginalPriorFactor(prior);
}

bool MarginalPriorFactor::Evaluate(double const* const* parameters, double* residuals,
                                   double** jacobians) const {
  using Jet4 = ceres::Jet<double, 4>;
  const int nr = num_residuals();
  Eigen::VectorXd delta(prior_.tangent_dim());
  std::vector<Eigen::Matrix<double, 3, 4>> dq(prior_.keys.size());
  for (size_t i = 0; i < prior_.keys.size(); ++i) {
    const double* x = parameters[i];
    const double* xl = prior_.linearization_point[i].data();
    const int off = offsets_[i];
    if (prior_.types[i] == BlockType::kPose) {
      for (int k = 0; k < 3; ++k) delta[off + k] = x[k] - xl[k];
      const Eigen::Quaterniond ql(xl[6], xl[3], xl[4], xl[5]);
      if (jacobians != nullptr) {
        // Ambient coefficient order (x, y, z, w) = Jet derivative slots 0..3.
        const Eigen::Quaternion<Jet4> q(Jet4(x[6], 3), Jet4(x[3], 0), Jet4(x[4], 1),
                                        Jet4(x[5], 2));
        const Eigen::Matrix<Jet4, 3, 1> m = QuaternionMinus(q, ql);
        for (int k = 0; k < 3; ++k) {
          delta[off + 3 + k] = m[k].a;
          dq[i].row(k) = m[k].v.transpose();
        }
      } else {
        const Eigen::Quaterniond q(x[6], x[3], x[4], x[5]);
        delta.segment<3>(off + 3) = QuaternionMinus(q, ql);
      }
    } else {
      for (int k = 0; k < prior_.ambient[i]; ++k) delta[off + k] = x[k] - xl[k];
    }
  }
  Eigen::Map<Eigen::VectorXd> r(residuals, nr);
  r = prior_.r0 + prior_.A * delta;
  if (jacobians == nullptr) return true;
  for (size_t i = 0; i < prior_.keys.size(); ++i) {
    if (jacobians[i] == nullptr) continue;
    const int off = offsets_[i];
    const int na = prior_.ambient[i];
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
        jacobians[i], nr, na);
    if (prior_.types[i] == BlockType::kPose) {
      J.leftCols<3>() = prior_.A.middleCols<3>(off);
      J.rightCols<4>() = prior_.A.middleCols<3>(off + 3) * dq[i];
    } else {
      J = prior_.A.middleCols(off, na);
    }
  }
  return true;
}

}  // namespace viwid::est
