// f_l1l2_12pt: F, lambda1, lambda2 from 12 points as the generalized eigenvalue
// problem (D1 + lambda2 D2) v = 0 of the seed's §5, Eq. (26), rewritten for
// u2^T F u1 = 0, u_i = (x_i, y_i, 1 + lambda_i r_i^2). The seed writes the
// transpose; here lambda1 rides on F's third column and lambda2 on its third row.
//
// With v = (f11 f12 f13 f21 f22 f23 f31 f32 f33, f13 l1, f23 l1, f33 l1), point i gives
//   D1 row: (x2x1, x2y1, x2, y2x1, y2y1, y2, x1, y1, 1, x2 r1^2, y2 r1^2, r1^2)
//   D2 row: r2^2 (0, 0, 0, 0, 0, 0, x1, y1, 1, 0, 0, r1^2)
// D2 is zero outside the columns of f31, f32, f33, f33 l1; the other eight give
// the seed's eight infinite eigenvalues, removed exactly by structured_pencil_roots,
// which leaves at most four finite solutions.
//
// More than 12 points: the least-squares pencil of overdetermined_pencil.h, the
// same eight columns eliminated and lambda2 carried by (f31, f32, f33, f33 l1).
#include <algorithm>

#include "radialinit/solvers/overdetermined_pencil.h"
#include "radialinit/solvers/solvers.h"
#include "radialinit/solvers/structured_pencil.h"

namespace radialinit {

namespace {

// v in the order of the header; appends the solution unless it is degenerate.
void push_solution(const Eigen::Matrix<double, 12, 1>& z, double lambda2, RadialSolutions* out) {
  // lambda1: least-squares ratio of (f13 l1, f23 l1, f33 l1) to (f13, f23, f33).
  const Eigen::Vector3d base(z(2), z(5), z(8)), scaled(z(9), z(10), z(11));
  const double den = base.squaredNorm();
  if (!(den > 0.0)) return;
  const double lambda1 = base.dot(scaled) / den;
  Eigen::Matrix3d F;
  F << z(0), z(1), z(2), z(3), z(4), z(5), z(6), z(7), z(8);
  if (!std::isfinite(lambda1) || !(F.norm() > 0.0)) return;
  out->push_back({canonical_matrix(F), lambda1, lambda2});
}

int least_squares(const Points2& x1, const Points2& x2, Eigen::Index n, RadialSolutions* out) {
  Eigen::Matrix<double, Eigen::Dynamic, 8> AZ(n, 8);
  std::array<Eigen::Matrix<double, Eigen::Dynamic, 4>, 2> C{Eigen::Matrix<double, Eigen::Dynamic, 4>(n, 4),
                                                             Eigen::Matrix<double, Eigen::Dynamic, 4>(n, 4)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = x1[i](0), v = x1[i](1), r1 = x1[i].squaredNorm();
    const double p = x2[i](0), q = x2[i](1), r2 = x2[i].squaredNorm();
    AZ.row(i) << p * u, p * v, p, q * u, q * v, q, p * r1, q * r1;
    C[0].row(i) << u, v, 1.0, r1;
    C[1].row(i) = r2 * C[0].row(i);
  }
  if (!AZ.allFinite() || !C[1].allFinite()) return 0;  // coordinates too large to square
  for (const auto& root : OverdeterminedPencil<8, 4, 1>(AZ, C).roots(4)) {
    const auto& y = root.z;  // (f11 f12 f13 f21 f22 f23, f13 l1, f23 l1 | f31 f32 f33, f33 l1)
    Eigen::Matrix<double, 12, 1> z;
    z << y.head<6>(), y.segment<3>(8), y(6), y(7), y(11);
    push_solution(z, root.lambda, out);
  }
  return static_cast<int>(out->size());
}

}  // namespace

int f_l1l2_12pt(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  out->clear();
  const Eigen::Index n = static_cast<Eigen::Index>(std::min(x1.size(), x2.size()));
  if (n < 12) return 0;
  if (n > 12) return least_squares(x1, x2, n, out);
  Eigen::Matrix<double, 12, 12> D1, D2;
  for (int i = 0; i < 12; ++i) {
    const double u = x1[i](0), v = x1[i](1), r1 = x1[i].squaredNorm();
    const double p = x2[i](0), q = x2[i](1), r2 = x2[i].squaredNorm();
    D1.row(i) << p * u, p * v, p, q * u, q * v, q, u, v, 1.0, p * r1, q * r1, r1;
    D2.row(i) << 0, 0, 0, 0, 0, 0, r2 * u, r2 * v, r2, 0, 0, r2 * r1;
  }
  if (!D1.allFinite() || !D2.allFinite()) return 0;  // coordinates too large to square
  for (const auto& root : structured_pencil_roots<12, 4>(D1, D2, {6, 7, 8, 11})) push_solution(root.z, root.lambda, out);
  return static_cast<int>(out->size());
}

}  // namespace radialinit
