#include "radialinit/robust/epipolar_residual.h"

namespace radialinit {

namespace {

// d/dM of the bilinear form a^T M b, row-major.
Eigen::Matrix<double, 9, 1> outer9(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  Eigen::Matrix<double, 9, 1> o;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) o(3 * i + j) = a(i) * b(j);
  return o;
}

}  // namespace

bool sampson_residual_jacobian(const EpipolarModel& m, const Point2& x1, const Point2& x2,
                               const PixelScales& s, ResidualJacobian* out) {
  const Eigen::Matrix3d& M = m.M;
  const double l1 = m.lambda1, l2 = m.lambda2;
  const Eigen::Vector3d u1 = lift(x1, l1), u2 = lift(x2, l2);
  // du/dx and du/dy of the division-model lift in each image.
  const Eigen::Vector3d p1(1.0, 0.0, 2.0 * l1 * x1(0)), q1(0.0, 1.0, 2.0 * l1 * x1(1));
  const Eigen::Vector3d p2(1.0, 0.0, 2.0 * l2 * x2(0)), q2(0.0, 1.0, 2.0 * l2 * x2(1));
  const Eigen::Vector3d g1 = M.transpose() * u2, g2 = M * u1;
  const double c = u2.dot(g2);
  const double a1 = g1.dot(p1), b1 = g1.dot(q1), a2 = p2.dot(g2), b2 = q2.dot(g2);
  const double n2 = (a1 * a1 + b1 * b1) * s.inv_sq1 + (a2 * a2 + b2 * b2) * s.inv_sq2;
  if (!(n2 > 0.0) || !std::isfinite(n2)) return false;
  const double n = std::sqrt(n2);
  const double r = c / n;
  // dr = (dc - r dn) / n with dn = [(a1 da1 + b1 db1)/s1^2 + (a2 da2 + b2 db2)/s2^2] / n.
  const double w1 = s.inv_sq1 / n, w2 = s.inv_sq2 / n;
  out->r = r;
  out->dM = (outer9(u2, u1) -
             r * (w1 * (a1 * outer9(u2, p1) + b1 * outer9(u2, q1)) +
                  w2 * (a2 * outer9(p2, u1) + b2 * outer9(q2, u1)))) / n;
  // lambda1 moves u1 (by r1^2 e3) and p1, q1 (by 2x e3, 2y e3); lambda2 likewise.
  const double r1sq = x1.squaredNorm(), r2sq = x2.squaredNorm();
  {
    const double dc = r1sq * g1(2);
    const double da1 = 2.0 * x1(0) * g1(2), db1 = 2.0 * x1(1) * g1(2);
    const double da2 = r1sq * p2.dot(M.col(2)), db2 = r1sq * q2.dot(M.col(2));
    out->dl1 = (dc - r * (w1 * (a1 * da1 + b1 * db1) + w2 * (a2 * da2 + b2 * db2))) / n;
  }
  {
    const double dc = r2sq * g2(2);
    const double da2 = 2.0 * x2(0) * g2(2), db2 = 2.0 * x2(1) * g2(2);
    const double da1 = r2sq * M.row(2).dot(p1), db1 = r2sq * M.row(2).dot(q1);
    out->dl2 = (dc - r * (w1 * (a1 * da1 + b1 * db1) + w2 * (a2 * da2 + b2 * db2))) / n;
  }
  return std::isfinite(r);
}

}  // namespace radialinit
