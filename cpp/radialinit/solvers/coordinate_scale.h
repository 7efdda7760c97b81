// Per-instance rescaling of the image coordinates for the F Gröbner solvers
// (f_l1l2_9pt, f_l_8pt), so that their templates see points of RMS radius 1
// whatever the units and λ.
//
// The division model is invariant under a rescaling: with y = x / ρ and μ = λ ρ²,
//   u(x, λ) = (x, 1 + λ |x|²) = (ρ y, 1 + μ |y|²) = D u(y, μ),  D = diag(ρ, ρ, 1).
// So u2(x)ᵀ F u1(x) = u2(y)ᵀ (D F D) u1(y): a solution (F', μ) of the scaled
// problem is the solution F = D⁻¹ F' D⁻¹, λ = μ / ρ² of the original one, and
// F33 = F'33, so the chart F33 = 1 of the templates is the same in both. In the
// templates' unknowns this is the substitution F_ij = F'_ij / (d_i d_j),
// λ = μ / ρ² (d = (ρ, ρ, 1)): a fixed scaling of every monomial, which keeps
// each equation's support and so the template's structure.
// Not used by e_l_6pt: there D E D is not essential, and written on
// E = D⁻¹ M D⁻¹ the rescaled system measured worse (bench_lambda_range.py,
// README), calibrated coordinates being well scaled for E already.
#pragma once

#include <cmath>

#include <Eigen/Dense>

#include "radialinit/types.h"

namespace radialinit {

class CoordinateScale {
 public:
  // ρ = the root mean square radius of all points of both images (1 if that
  // is not a positive finite number, or when `enabled` is false).
  CoordinateScale(const Points2& x1, const Points2& x2, bool enabled) {
    if (!enabled) return;
    double sum = 0.0;
    for (const Point2& p : x1) sum += p.squaredNorm();
    for (const Point2& p : x2) sum += p.squaredNorm();
    const double rho = std::sqrt(sum / static_cast<double>(x1.size() + x2.size()));
    if (std::isfinite(rho) && rho > 0.0) rho_ = rho;
  }

  // y = x / ρ.
  Points2 scaled(const Points2& x) const {
    Points2 y(x.size());
    for (size_t i = 0; i < x.size(); ++i) y[i] = x[i] / rho_;
    return y;
  }

  // λ = μ / ρ².
  double lambda(double mu) const { return mu / (rho_ * rho_); }

  // F = D⁻¹ F' D⁻¹, D = diag(ρ, ρ, 1): entry (i, j) divided by d_i d_j.
  Eigen::Matrix3d matrix(const Eigen::Matrix3d& F_scaled) const {
    const Eigen::Vector3d d_inv(1.0 / rho_, 1.0 / rho_, 1.0);
    return (d_inv * d_inv.transpose()).cwiseProduct(F_scaled);
  }

 private:
  double rho_ = 1.0;
};

}  // namespace radialinit
