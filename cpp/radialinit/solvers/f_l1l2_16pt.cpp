// f_l1l2_16pt: F, lambda1, lambda2 from 16 or more points, linear (seed §6.1.3 (iv)).
// For u2^T F u1 = 0, u_i = (x_i, y_i, 1 + lambda_i r_i^2), lambda1 rides on F's
// third column and lambda2 on its third row, so the constraint is linear in the
// 16 monomials
//   v = (f11, f12, f21, f22, f13, f13 l1, f23, f23 l1, f31, f31 l2, f32, f32 l2,
//        f33, f33 l1, f33 l2, f33 l1 l2)
// with point row (x2x1, x2y1, y2x1, y2y1, x2, x2 r1^2, y2, y2 r1^2, x1, x1 r2^2,
// y1, y1 r2^2, 1, r1^2, r2^2, r1^2 r2^2). v is the smallest right singular vector
// of the N x 16 matrix; each lambda is the least-squares ratio of the entries
// carrying it to their partners, and F is projected to rank 2.
#include <algorithm>
#include <array>
#include <utility>

#include "radialinit/solvers/solvers.h"

namespace radialinit {

namespace {

// argmin_l sum_k (v[b_k] - l v[a_k])^2 over the pairs (a_k, b_k = a_k * lambda).
double ratio(const Eigen::Matrix<double, 16, 1>& v, const std::array<std::pair<int, int>, 4>& pairs) {
  double num = 0.0, den = 0.0;
  for (const auto& [a, b] : pairs) num += v(a) * v(b), den += v(a) * v(a);
  return num / den;
}

}  // namespace

int f_l1l2_16pt(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  out->clear();
  const Eigen::Index n = static_cast<Eigen::Index>(std::min(x1.size(), x2.size()));
  if (n < 16) return 0;
  Eigen::Matrix<double, Eigen::Dynamic, 16> D(n, 16);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = x1[i](0), v = x1[i](1), r1 = x1[i].squaredNorm();
    const double p = x2[i](0), q = x2[i](1), r2 = x2[i].squaredNorm();
    D.row(i) << p * u, p * v, q * u, q * v, p, p * r1, q, q * r1, u, u * r2, v, v * r2, 1.0, r1, r2, r1 * r2;
  }
  if (!D.allFinite()) return 0;  // coordinates too large to square
  // v: D's smallest right singular vector = R's, with D = Q R. The eigenvector
  // of R^T R is fast but squares the condition number; one step of inverse
  // iteration, v <- (R^T R)^{-1} v by two triangular solves, restores SVD accuracy.
  const Eigen::HouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, 16>> qr(D);
  const Eigen::Matrix<double, 16, 16> R = qr.matrixQR().topRows<16>().triangularView<Eigen::Upper>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 16, 16>> eig(R.transpose() * R);
  Eigen::Matrix<double, 16, 1> m = eig.eigenvectors().col(0);
  Eigen::Matrix<double, 16, 1> refined = R.transpose().triangularView<Eigen::Lower>().solve(m);
  R.triangularView<Eigen::Upper>().solveInPlace(refined);
  if (refined.allFinite() && refined.norm() > 0.0) m = refined.normalized();
  const double lambda1 = ratio(m, {{{4, 5}, {6, 7}, {12, 13}, {14, 15}}});
  const double lambda2 = ratio(m, {{{8, 9}, {10, 11}, {12, 14}, {13, 15}}});
  Eigen::Matrix3d F;
  F << m(0), m(1), m(4), m(2), m(3), m(6), m(8), m(10), m(12);
  const Eigen::JacobiSVD<Eigen::Matrix3d> f_svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s(f_svd.singularValues()(0), f_svd.singularValues()(1), 0.0);
  F = f_svd.matrixU() * s.asDiagonal() * f_svd.matrixV().transpose();
  if (!std::isfinite(lambda1) || !std::isfinite(lambda2) || !F.allFinite() || !(F.norm() > 0.0)) return 0;
  out->push_back({canonical_matrix(F), lambda1, lambda2});
  return 1;
}

}  // namespace radialinit
