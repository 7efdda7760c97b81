// f_l_9pt: F and one lambda from 9 points, Fitzgibbon's quadratic eigenvalue
// problem (D1 + lambda D2 + lambda^2 D3) f = 0 (Fitzgibbon, CVPR 2001, Eq. 9),
// for u2^T F u1 = 0, u_i = (x_i, y_i, 1 + lambda r_i^2), f = F row-major.
//
// Point i gives the rows
//   D1: (x2x1, x2y1, x2, y2x1, y2y1, y2, x1, y1, 1)
//   D2: (0, 0, x2 r1^2, 0, 0, y2 r1^2, x1 r2^2, y1 r2^2, r1^2 + r2^2)
//   D3: (0, ..., 0, r1^2 r2^2)
// D3 has rank one (only f33), so the companion linearisation needs a single
// extra unknown g = lambda f33 instead of nine: z = (f, g) solves the 10 x 10 pencil
//   [D1 0; 0 1] z + lambda [D2 d3; -e33^T 0] z = 0,
// whose second matrix is zero in the columns of f11, f12, f21, f22; those four
// infinite eigenvalues are removed exactly (structured_pencil_roots), leaving
// at most six finite ones.
//
// More than 9 points: the least-squares QEP of overdetermined_pencil.h, with
// (f11, f12, f21, f22) eliminated and lambda carried by (f13, f23, f31, f32, f33).
#include <algorithm>

#include "radialinit/solvers/overdetermined_pencil.h"
#include "radialinit/solvers/solvers.h"
#include "radialinit/solvers/structured_pencil.h"

namespace radialinit {

namespace {

int least_squares(const Points2& x1, const Points2& x2, Eigen::Index n, RadialSolutions* out) {
  Eigen::Matrix<double, Eigen::Dynamic, 4> AZ(n, 4);
  std::array<Eigen::Matrix<double, Eigen::Dynamic, 5>, 3> C;
  for (auto& c : C) c.setZero(n, 5);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = x1[i](0), v = x1[i](1), r1 = x1[i].squaredNorm();
    const double p = x2[i](0), q = x2[i](1), r2 = x2[i].squaredNorm();
    AZ.row(i) << p * u, p * v, q * u, q * v;
    C[0].row(i) << p, q, u, v, 1.0;
    C[1].row(i) << p * r1, q * r1, u * r2, v * r2, r1 + r2;
    C[2](i, 4) = r1 * r2;
  }
  if (!AZ.allFinite() || !C[2].allFinite() || !C[1].allFinite()) return 0;  // too large to square
  for (const auto& root : OverdeterminedPencil<4, 5, 2>(AZ, C).roots(6)) {
    const auto& z = root.z;  // (f11, f12, f21, f22, f13, f23, f31, f32, f33)
    Eigen::Matrix3d F;
    F << z(0), z(1), z(4), z(2), z(3), z(5), z(6), z(7), z(8);
    if (!(F.norm() > 0.0)) continue;  // underflow
    out->push_back({canonical_matrix(F), root.lambda, root.lambda});
  }
  return static_cast<int>(out->size());
}

}  // namespace

int f_l_9pt(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  out->clear();
  const Eigen::Index n = static_cast<Eigen::Index>(std::min(x1.size(), x2.size()));
  if (n < 9) return 0;
  if (n > 9) return least_squares(x1, x2, n, out);
  Eigen::Matrix<double, 10, 10> A = Eigen::Matrix<double, 10, 10>::Zero(), B = A;
  for (int i = 0; i < 9; ++i) {
    const double u = x1[i](0), v = x1[i](1), r1 = x1[i].squaredNorm();
    const double p = x2[i](0), q = x2[i](1), r2 = x2[i].squaredNorm();
    A.row(i) << p * u, p * v, p, q * u, q * v, q, u, v, 1.0, 0.0;
    B.row(i) << 0, 0, p * r1, 0, 0, q * r1, u * r2, v * r2, r1 + r2, r1 * r2;
  }
  if (!A.allFinite() || !B.allFinite()) return 0;  // coordinates too large to square
  A(9, 9) = 1.0;   // g
  B(9, 8) = -1.0;  // - lambda f33
  for (const auto& root : structured_pencil_roots<10, 6>(A, B, {2, 5, 6, 7, 8, 9})) {
    Eigen::Matrix3d F;
    F << root.z(0), root.z(1), root.z(2), root.z(3), root.z(4), root.z(5), root.z(6), root.z(7), root.z(8);
    if (!(F.norm() > 0.0)) continue;
    out->push_back({canonical_matrix(F), root.lambda, root.lambda});
  }
  return static_cast<int>(out->size());
}

}  // namespace radialinit
