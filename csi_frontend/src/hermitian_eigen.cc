#include "viwid/csi/hermitian_eigen.h"

namespace viwid::csi {

bool HermitianEigen::Compute(const Eigen::MatrixXcd& r, bool with_vectors) {
  if (r.rows() != r.cols() || r.rows() == 0 || !r.allFinite()) return false;
  const int options = with_vectors ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly;
  if (r.rows() == 4) {
    fixed4_.compute(Eigen::Matrix4cd(r), options);
    if (fixed4_.info() != Eigen::Success) return false;
    values_ = fixed4_.eigenvalues();
    if (with_vectors) vectors_ = fixed4_.eigenvectors();
    return true;
  }
  dynamic_.compute(r, options);
  if (dynamic_.info() != Eigen::Success) return false;
  values_ = dynamic_.eigenvalues();
  if (with_vectors) vectors_ = dynamic_.eigenvectors();
  return true;
}

}  // namespace viwid::csi
