#include "viwid/estimator/marginalization.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Eigenvalues>

#include "viwid/estimator/pose.h"

namespace viwid::est {

int MarginalPrior::tangent_dim() const {
  int n = 0;
  for (size_t i = 0; i < keys.size(); ++i) n += types[i] == BlockType::kPose ? 6 : ambient[i];
  return n;
}

int MarginalPrior::TangentOffset(size_t i) const {
  int n = 0;
  for (size_t k = 0; k < i; ++k) n += types[k] == BlockType::kPose ? 6 : ambient[k];
  return n;
}

int MarginalPrior::Find(const BlockKey& key) const {
  for (size_t i = 0; i < keys.size(); ++i) {
    if (keys[i] == key) return static_cast<int>(i);
  }
  return -1;
}

double RobustWeight(const ceres::LossFunction* loss, double squared_norm) {
  if (loss == nullptr) return 1.0;
  double rho[3];
  loss->Evaluate(squared_norm, rho);
  return std::sqrt(std::max(rho[1], 0.0));
}

void InformationSquareRoot(const Eigen::MatrixXd& H, const Eigen::VectorXd& b,
                           const MarginalizationOptions& options, Eigen::MatrixXd* A,
                           Eigen::VectorXd* r0, int* dropped) {
  const int n = static_cast<int>(H.rows());
  if (n == 0) {
    A->resize(0, 0);
    r0->resize(0);
    if (dropped) *dropped = 0;
    return;
  }
  const Eigen::MatrixXd Hs = 0.5 * (H + H.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hs);
  const Eigen::VectorXd& lambda = es.eigenvalues();  // ascending
  const double threshold =
      std::max(options.eigenvalue_threshold_absolute,
               options.eigenvalue_threshold_relative * std::max(0.0, lambda[n - 1]));
  int first = 0;
  while (first < n && !(lambda[first] > threshold)) ++first;
  const int rank = n - first;
  const Eigen::MatrixXd V = es.eigenvectors().rightCols(rank);
  const Eigen::VectorXd l = lambda.tail(rank);
  *A = l.cwiseSqrt().asDiagonal() * V.transpose();
  *r0 = l.cwiseSqrt().cwiseInverse().asDiagonal() * (V.transpose() * b);
  if (dropped) *dropped = first;
}

Eigen::MatrixXd MarginalCovariance(const Eigen::MatrixXd& H, int offset, int size) {
  const Eigen::MatrixXd Hs = 0.5 * (H + H.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hs);
  const Eigen::VectorXd& lambda = es.eigenvalues();
  const double threshold = std::max(1e-12, 1e-13 * lambda.cwiseAbs().maxCoeff());
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(lambda.size());
  for (int k = 0; k < lambda.size(); ++k) {
    if (lambda[k] > threshold) inv[k] = 1.0 / lambda[k];
  }
  const Eigen::MatrixXd Vb = es.eigenvectors().middleRows(offset, size);
  return Vb * inv.asDiagonal() * Vb.transpose();
}

MarginalizationResult Marginalize(const std::vector<LinearizedFactor>& factors,
                                  const std::vector<BlockKey>& marginalize,
                                  const MarginalizationOptions& options) {
  MarginalizationResult result;
  // Collect the blocks: marginalized ones first (in the order given), then kept ones by key.
  std::map<BlockKey, BlockRef> kept_refs;
  std::map<BlockKey, BlockRef> marg_refs;
  for (const LinearizedFactor& f : factors) {
    for (const BlockRef& b : f.blocks) {
      const bool is_marg =
          std::find(marginalize.begin(), marginalize.end(), b.key) != marginalize.end();
      auto [it, inserted] = (is_marg ? marg_refs : kept_refs).emplace(b.key, b);
      if (!inserted && it->second.linearization == nullptr)
        it->second.linearization = b.linearization;
    }
  }
  // Each block's linearization point, one per block for all its factors.
  auto lin_point = [&](const BlockKey& key) -> const double* {
    auto it = marg_refs.find(key);
    const BlockRef& ref = it != marg_refs.end() ? it->second : kept_refs.at(key);
    return ref.linearization != nullptr ? ref.linearization : ref.values;
  };
  std::map<BlockKey, int> offset;
  int n = 0;
  for (const BlockKey& k : marginalize) {
    auto it = marg_refs.find(k);
    if (it == marg_refs.end()) continue;
    offset[k] = n;
    n += it->second.tangent();
  }
  const int m = n;
  for (const auto& [k, ref] : kept_refs) {
    offset[k] = n;
    n += ref.tangent();
  }

  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  const std::unique_ptr<ceres::Manifold> pose_manifold = MakePoseManifold();
  result.factor_weights.reserve(factors.size());
  for (const LinearizedFactor& f : factors) {
    const int nr = f.cost->num_residuals();
    const size_t nb = f.blocks.size();
    std::vector<const double*> params(nb), current(nb);
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jac(nb);
    std::vector<double*> jac_ptr(nb);
    bool moved = false;
    for (size_t i = 0; i < nb; ++i) {
      params[i] = lin_point(f.blocks[i].key);
      current[i] = f.blocks[i].values;
      moved = moved || params[i] != current[i];
      jac[i].resize(nr, f.blocks[i].ambient);
      jac_ptr[i] = jac[i].data();
    }
    Eigen::VectorXd r(nr);
    if (!f.cost->Evaluate(params.data(), r.data(), jac_ptr.data()) || !r.allFinite()) {
      return result;  // ok = false
    }
    if (moved && !f.cost->Evaluate(current.data(), r.data(), nullptr)) return result;
    const double w = RobustWeight(f.loss, r.squaredNorm());  // of the current residual
    result.factor_weights.push_back(w);
    // Tangent Jacobian of the whole factor in the global ordering.
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nr, n);
    for (size_t i = 0; i < nb; ++i) {
      const BlockRef& b = f.blocks[i];
      const int off = offset.at(b.key);
      if (b.type == BlockType::kPose) {
        Eigen::Matrix<double, 7, 6, Eigen::RowMajor> P;
        pose_manifold->PlusJacobian(params[i], P.data());
        J.block(0, off, nr, 6) += jac[i] * P;
        // The current residual carried to the linearization point.
        if (params[i] != current[i]) r -= J.block(0, off, nr, 6) * PoseMinus(current[i], params[i]);
      } else {
        J.block(0, off, nr, b.ambient) += jac[i];
        if (params[i] != current[i]) {
          r -= jac[i] * (Eigen::Map<const Eigen::VectorXd>(current[i], b.ambient) -
                         Eigen::Map<const Eigen::VectorXd>(params[i], b.ambient));
        }
      }
    }
    if (!J.allFinite() || !r.allFinite()) return result;
    J *= w;
    r *= w;
    H.noalias() += J.transpose() * J;
    g.noalias() += J.transpose() * r;
  }

  // Schur complement of the marginalized blocks (rank-safe pseudo-inverse of H_mm).
  const int k = n - m;
  Eigen::MatrixXd Hk = H.bottomRightCorner(k, k);
  Eigen::VectorXd gk = g.tail(k);
  if (m > 0) {
    const Eigen::MatrixXd Hmm = 0.5 * (H.topLeftCorner(m, m) + H.topLeftCorner(m, m).transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hmm);
    const Eigen::VectorXd& lambda = es.eigenvalues();
    const double thr = std::max(options.eigenvalue_threshold_absolute,
                                options.eigenvalue_threshold_relative * lambda.maxCoeff());
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(m);
    for (int i = 0; i < m; ++i) {
      if (lambda[i] > thr) inv[i] = 1.0 / lambda[i];
    }
    const Eigen::MatrixXd Hmm_pinv = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
    const Eigen::MatrixXd Hkm = H.bottomLeftCorner(k, m);
    Hk.noalias() -= Hkm * Hmm_pinv * Hkm.transpose();
    gk.noalias() -= Hkm * (Hmm_pinv * g.head(m));
  }

  MarginalPrior& p = result.prior;
  for (const auto& [key, ref] : kept_refs) {
    p.keys.push_back(key);
    p.types.push_back(ref.type);
    p.ambient.push_back(ref.ambient);
    const double* x = lin_point(key);
    p.linearization_point.emplace_back(x, x + ref.ambient);
  }
  InformationSquareRoot(Hk, gk, options, &p.A, &p.r0, &result.dropped_dimensions);
  result.ok = p.A.allFinite() && p.r0.allFinite();
  return result;
}

}  // namespace viwid::est
