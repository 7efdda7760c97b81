#include "radialinit/robust/fixed_lambda_linear.h"

namespace radialinit {

bool fixed_lambda_linear(const Points2& x1, const Points2& x2, const std::vector<int>& subset,
                         double lambda1, double lambda2, bool essential, EpipolarModel* out) {
  if (subset.size() < 8) return false;
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 9, 1> a;
  for (int i : subset) {
    const Eigen::Vector3d u1 = lift(x1[i], lambda1), u2 = lift(x2[i], lambda2);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) a(3 * r + c) = u2(r) * u1(c);  // u2^T M u1, M row-major
    AtA.selfadjointView<Eigen::Lower>().rankUpdate(a);
  }
  AtA = AtA.selfadjointView<Eigen::Lower>();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(AtA);
  if (eig.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, 9, 1> f = eig.eigenvectors().col(0);
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = f(3 * r + c);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s = svd.singularValues();
  s(2) = 0.0;
  if (essential) s(0) = s(1) = 1.0;
  if (!(s(1) > 0.0)) return false;
  M = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  if (!M.allFinite()) return false;
  out->M = canonical_matrix(M);
  out->lambda1 = lambda1;
  out->lambda2 = lambda2;
  return true;
}

}  // namespace radialinit
