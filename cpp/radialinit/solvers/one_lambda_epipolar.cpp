#include "radialinit/solvers/one_lambda_epipolar.h"

#include <cmath>
#include <stdexcept>

namespace radialinit {

Eigen::Matrix<double, 1, 15> one_lambda_epipolar_row(const Point2& x1, const Point2& x2) {
  const double a = x1(0), b = x1(1), c = x2(0), d = x2(1);
  const double r1 = a * a + b * b, r2 = c * c + d * d;
  Eigen::Matrix<double, 1, 15> row;
  row << c * a, c * b, d * a, d * b, c * r1, c, d * r1, d, r2 * a, r2 * b, r1 * r2, a, b, r1 + r2, 1.0;
  return row;
}

namespace {

// A Gauss–Newton step this small (relative to the entries of M, the largest
// being 1, and λ) ends the polishing: measured on 5000 instances each, the λ
// errors are those of the full iterations (median and p95 within 0.01 in log10).
constexpr double kConvergedStep = 1e-8;

// The minimal solvers polish on at most kMaxPoints points: one residual a point,
// det M, and the nine of the trace constraint (essential). Fixed-capacity
// storage: a polishing step allocates nothing.
constexpr int kMaxPoints = 8;
constexpr int kMaxRows = kMaxPoints + 10;
using Residuals = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1>;
using Jacobian = Eigen::Matrix<double, Eigen::Dynamic, 10, 0, kMaxRows, 10>;  // 9 entries of M, then λ
using ReducedJacobian = Eigen::Matrix<double, Eigen::Dynamic, 9, 0, kMaxRows, 9>;

Eigen::Matrix3d unit_matrix(int k) {
  Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
  D(k / 3, k % 3) = 1.0;
  return D;
}

// Residuals and their derivatives with respect to all nine entries of M
// (row-major) and λ.
void linearize(const Points2& x1, const Points2& x2, bool essential, const Eigen::Matrix3d& M,
               double lambda, Residuals* r, Jacobian* J) {
  const int n = static_cast<int>(x1.size());
  const int m = n + 1 + (essential ? 9 : 0);
  r->resize(m);
  J->setZero(m, 10);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d u1 = lift(x1[i], lambda), u2 = lift(x2[i], lambda);
    (*r)(i) = u2.dot(M * u1);
    const Eigen::Matrix3d d = u2 * u1.transpose();
    for (int k = 0; k < 9; ++k) (*J)(i, k) = d(k / 3, k % 3);
    (*J)(i, 9) = x2[i].squaredNorm() * M.row(2).dot(u1) + x1[i].squaredNorm() * M.col(2).dot(u2);
  }
  // d det M / d M = cofactor matrix.
  Eigen::Matrix3d cof;
  cof.row(0) = M.row(1).cross(M.row(2));
  cof.row(1) = M.row(2).cross(M.row(0));
  cof.row(2) = M.row(0).cross(M.row(1));
  (*r)(n) = M.row(0).dot(cof.row(0));
  for (int k = 0; k < 9; ++k) (*J)(n, k) = cof(k / 3, k % 3);
  if (!essential) return;
  // T(M) = 2 M Mᵀ M − tr(M Mᵀ) M; dT = 2 (D MᵀM + M Dᵀ M + M Mᵀ D) − 2 tr(Mᵀ D) M − tr(M Mᵀ) D.
  const Eigen::Matrix3d MtM = M.transpose() * M, MMt = M * M.transpose();
  const double tr = MMt.trace();
  const Eigen::Matrix3d T = 2.0 * MMt * M - tr * M;
  for (int q = 0; q < 9; ++q) (*r)(n + 1 + q) = T(q / 3, q % 3);
  for (int k = 0; k < 9; ++k) {
    const Eigen::Matrix3d D = unit_matrix(k);
    const Eigen::Matrix3d dT = 2.0 * (D * MtM + M * D.transpose() * M + MMt * D) -
                               2.0 * M(k / 3, k % 3) * M - tr * D;
    for (int q = 0; q < 9; ++q) (*J)(n + 1 + q, k) = dT(q / 3, q % 3);
  }
}

}  // namespace

void refine_one_lambda(const Points2& x1, const Points2& x2, bool essential, int iterations,
                       Eigen::Matrix3d* M, double* lambda) {
  Eigen::Index fr, fc;
  M->cwiseAbs().maxCoeff(&fr, &fc);
  if (!((*M)(fr, fc) != 0.0) || !M->allFinite() || !std::isfinite(*lambda)) return;
  if (x1.size() > static_cast<size_t>(kMaxPoints) || x1.size() != x2.size())
    throw std::invalid_argument("refine_one_lambda: at most 8 point pairs, the same number in both images");
  Eigen::Matrix3d A = *M / (*M)(fr, fc);
  double lam = *lambda;
  const int fixed = static_cast<int>(fr * 3 + fc);
  Residuals r;
  Jacobian J;
  linearize(x1, x2, essential, A, lam, &r, &J);
  double cost = r.squaredNorm();
  for (int it = 0; it < iterations && cost > 0.0; ++it) {
    ReducedJacobian Jf(J.rows(), 9);
    for (int k = 0, c = 0; k < 10; ++k)
      if (k != fixed) Jf.col(c++) = J.col(k);
    // Normal equations: a polishing step near a root, where their squared
    // condition costs digits of the (tiny) step only.
    const Eigen::Matrix<double, 9, 9> JtJ = Jf.transpose() * Jf;
    const Eigen::Matrix<double, 9, 1> step = JtJ.ldlt().solve(-(Jf.transpose() * r));
    if (!step.allFinite()) return;
    Eigen::Matrix3d A2 = A;
    for (int k = 0, c = 0; k < 9; ++k)
      if (k != fixed) A2(k / 3, k % 3) += step(c++);
    const double lam2 = lam + step(8);
    // Quadratic convergence: the error left after a step is of the order of
    // the step squared, at round-off once the step is below ~1e-8; such a
    // step is taken without evaluating its cost.
    if (step.norm() <= kConvergedStep * (1.0 + std::abs(lam))) {
      A = A2, lam = lam2;
      break;
    }
    Residuals r2;
    Jacobian J2;
    linearize(x1, x2, essential, A2, lam2, &r2, &J2);
    const double cost2 = r2.squaredNorm();
    if (!(cost2 < cost)) break;
    A = A2, lam = lam2, r = r2, J = J2, cost = cost2;
  }
  *M = A;
  *lambda = lam;
}

}  // namespace radialinit
