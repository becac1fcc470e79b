#include "viwid/estimator/block_covariance.h"

#include <ceres/crs_matrix.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <set>
#include <unordered_set>

namespace viwid::est {

std::optional<Eigen::MatrixXd> LastBlockMarginalCovariance(
    ceres::Problem* problem, const std::vector<double*>& order,
    const std::vector<ceres::ResidualBlockId>* residual_blocks) {
  // A block left out would silently be held constant by Evaluate: refuse.
  int variable = 0;
  {
    std::vector<double*> all;
    problem->GetParameterBlocks(&all);
    for (double* b : all) variable += problem->IsParameterBlockConstant(b) ? 0 : 1;
  }
  const std::set<double*> distinct(order.begin(), order.end());
  if (order.empty() || static_cast<int>(distinct.size()) != variable ||
      static_cast<int>(order.size()) != variable) {
    return std::nullopt;
  }
  for (double* b : order) {
    if (!problem->HasParameterBlock(b) || problem->IsParameterBlockConstant(b)) return std::nullopt;
  }
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = order;
  if (residual_blocks != nullptr) eo.residual_blocks = *residual_blocks;
  ceres::CRSMatrix crs;
  if (!problem->Evaluate(eo, nullptr, nullptr, nullptr, &crs)) return std::nullopt;
  const int n = crs.num_cols;
  const int size = problem->ParameterBlockTangentSize(order.back());
  if (size <= 0 || n < size ||
      !std::all_of(crs.values.begin(), crs.values.end(), [](double v) { return std::isfinite(v); })) {
    return std::nullopt;
  }
  const Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor, int>> J(
      crs.num_rows, n, static_cast<int>(crs.values.size()), crs.rows.data(), crs.cols.data(),
      crs.values.data());
  // Column-major first: the product of two column-major matrices was the
  // fastest of the forms tried (~2× the product with the row-major map).
  const Eigen::SparseMatrix<double> Jc = J;
  const Eigen::SparseMatrix<double> H = Jc.transpose() * Jc;
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> llt(H);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::SparseMatrix<double> L = llt.matrixL();
  // Rank test per pivot against its own diagonal: L_ii² is what is left of
  // H_ii once the earlier columns are eliminated, so L_ii²/H_ii is the share
  // of direction i that the others do not already explain — invariant to the
  // units of each block (a threshold relative to the largest pivot of all of
  // H refuses a metres-scale pose next to a tightly known block).
  const Eigen::VectorXd pivots = L.diagonal().cwiseAbs2();
  const Eigen::VectorXd diagonal = H.diagonal();
  for (int i = 0; i < n; ++i) {
    if (!(pivots[i] > 1e-12 * diagonal[i]) || !(diagonal[i] > 0.0)) return std::nullopt;
  }
  // L₂₂: the dense lower triangle of the last `size` columns.
  const Eigen::MatrixXd L22 = Eigen::MatrixXd(L.bottomRightCorner(size, size));
  const Eigen::MatrixXd L22inv =
      L22.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(size, size));
  Eigen::MatrixXd cov = L22inv.transpose() * L22inv;  // (L₂₂L₂₂ᵀ)⁻¹
  cov = 0.5 * (cov + cov.transpose());
  if (!cov.allFinite()) return std::nullopt;
  return cov;
}

std::vector<double*> PoseChainOrder(ceres::Problem* problem, const std::vector<double*>& poses) {
  std::vector<double*> blocks;
  problem->GetParameterBlocks(&blocks);
  const std::unordered_set<const double*> is_pose(poses.begin(), poses.end());
  const auto variable = [&](double* b) {
    return problem->HasParameterBlock(b) && !problem->IsParameterBlockConstant(b);
  };
  std::vector<double*> order;
  // Without the newest pose the last block would be another one's: empty
  // (LastBlockMarginalCovariance refuses it).
  if (poses.empty() || !variable(poses.back())) return order;
  order.reserve(blocks.size());
  for (size_t i = 0; i + 1 < poses.size(); ++i) {
    if (variable(poses[i])) order.push_back(poses[i]);
  }
  for (double* b : blocks) {
    if (is_pose.count(b) == 0 && variable(b)) order.push_back(b);
  }
  order.push_back(poses.back());
  return order;
}

}  // namespace viwid::est
