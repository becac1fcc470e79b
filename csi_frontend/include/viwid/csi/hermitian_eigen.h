// Sorted eigen-solve of the small Hermitian window covariance with
// Eigen::SelfAdjointEigenSolver: the fixed-size 4x4 solver for the common
// four-antenna case (no heap, unrolled; ~1.5x faster than the dynamic one
// in csi_bench), the dynamic one otherwise. Eigenvalues ascending.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace viwid::csi {

class HermitianEigen {
 public:
  // False if the solver failed or r is not square/finite.
  bool Compute(const Eigen::MatrixXcd& r, bool with_vectors = true);
  const Eigen::VectorXd& values() const { return values_; }    // ascending
  const Eigen::MatrixXcd& vectors() const { return vectors_; }  // columns, same order

 private:
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4cd> fixed4_;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> dynamic_;
  Eigen::VectorXd values_;
  Eigen::MatrixXcd vectors_;
};

}  // namespace viwid::csi
