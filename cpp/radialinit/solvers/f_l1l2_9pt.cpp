// F + λ1 + λ2 from 9 correspondences (seed §4.1), 24 solutions.
// Convention u2ᵀ F u1 = 0, u_i = (x, y, 1 + λ_i r²), F33 = 1; the derivation of
// the four equations in x = (F31, F32, λ1, λ2) is in
// scripts/templategen/problems/f_l1l2_9pt.py (the same steps, over Z_p).
#include <cmath>

#include <Eigen/Dense>

#include "radialinit/poly/elimination_template.h"
#include "radialinit/poly/polynomial.h"
#include "radialinit/solvers/coordinate_scale.h"
#include "radialinit/solvers/image_frame.h"
#include "radialinit/solvers/solvers.h"
#include "radialinit/solvers/variants.h"
#include "radialinit/templates/f_l1l2_9pt.h"
#if RADIALINIT_BENCHMARK_VARIANTS
#include "radialinit/templates/f_l1l2_9pt_small.h"
#include "radialinit/templates/f_l1l2_9pt_std.h"
#endif

namespace radialinit {

namespace {

using poly::MonomialSpace;
using poly::Polynomial;

const MonomialSpace& space() {
  static const MonomialSpace s(4, 5);
  return s;
}

// Exponents of the 7 trailing monomials [F32λ2, λ1λ2, F31, F32, λ1, λ2, 1] of
// the epipolar monomial vector (the support of every g_i).
constexpr int kGMonomials[7][4] = {{0, 1, 0, 1}, {0, 0, 1, 1}, {1, 0, 0, 0}, {0, 1, 0, 0},
                                   {0, 0, 1, 0}, {0, 0, 0, 1}, {0, 0, 0, 0}};

// One correspondence's row of the 9×16 epipolar system in the order [F11, F12,
// F21, F22, F13λ1, F13, F23λ1, F23, F31λ2 | F32λ2, λ1λ2, F31, F32, λ1, λ2, 1];
// G–J eliminated, the rows of G hold g_1..g_9 (eq 12).
Eigen::Matrix<double, 1, 16> epipolar_row(const Point2& x1, const Point2& x2) {
  const double a = x1(0), b = x1(1), c = x2(0), d = x2(1);
  const double r1 = a * a + b * b, r2 = c * c + d * d;
  Eigen::Matrix<double, 1, 16> row;
  row << c * a, c * b, d * a, d * b, c * r1, c, d * r1, d, r2 * a, r2 * b, r1 * r2, a, b, r1, r2, 1.0;
  return row;
}

std::vector<Polynomial> g_polynomials(const Eigen::Matrix<double, 9, 7>& G) {
  static const std::vector<int> index = [] {
    std::vector<int> idx;
    for (const auto& m : kGMonomials) idx.push_back(space().index(m));
    return idx;
  }();
  std::vector<Polynomial> g(9, Polynomial(space()));
  for (int i = 0; i < 9; ++i)
    for (int k = 0; k < 7; ++k) g[i][index[k]] = G(i, k);
  return g;
}

// Eq 14: the degree 2, 3, 3, 5 equations.
std::vector<Polynomial> reduced_system(const std::vector<Polynomial>& g) {
  const MonomialSpace& s = space();
  const Polynomial f31 = Polynomial::variable(s, 0), f32 = Polynomial::variable(s, 1);
  const Polynomial l1 = Polynomial::variable(s, 2), l2 = Polynomial::variable(s, 3);
  const Polynomial f13 = -g[5], f23 = -g[7];
  const Polynomial F[9] = {-g[0], -g[1], f13, -g[2], -g[3], f23, f31, f32,
                           Polynomial::constant(s, 1.0)};
  std::vector<Polynomial> eqs = {f31 * l2 + g[8], l1 * f13 + g[4], l1 * f23 + g[6], poly::det3(F)};
  for (Polynomial& e : eqs) {
    const double m = e.max_abs();  // row scaling: comparable pivots
    if (m > 0.0) e *= 1.0 / m;
  }
  return eqs;
}

// `rescale`: solve on the coordinates scaled to RMS radius 1 (coordinate_scale.h).
int solve_with(const poly::TemplateSolver& solver, const Points2& x1, const Points2& x2, bool rescale,
               RadialSolutions* out) {
  out->clear();
  const CoordinateScale scale(x1, x2, rescale);
  Eigen::Matrix<double, 9, 7> G;
  ImageFrame frame;
  // The block holds F31λ2 but not F32λ2: the first image's quarter turn matters.
  if (!eliminate_in_best_frame<9, 16>(scale.scaled(x1), scale.scaled(x2), epipolar_row, TurnedImage::kFirst, &G,
                                      &frame))
    return 0;
  const std::vector<Polynomial> g = g_polynomials(G);
  static thread_local std::vector<Eigen::VectorXd> xs;
  xs.clear();
  const std::vector<Polynomial> eqs = reduced_system(g);
  solver.solve(eqs, &xs);
  const poly::NewtonPolisher newton(eqs);
  for (Eigen::VectorXd& x : xs) {
    newton.polish(x.data(), 4);
    // Eq 13: back-substitution of the eliminated entries.
    Eigen::Matrix3d F;
    F << -g[0].evaluate(x.data()), -g[1].evaluate(x.data()), -g[5].evaluate(x.data()),
        -g[2].evaluate(x.data()), -g[3].evaluate(x.data()), -g[7].evaluate(x.data()), x(0), x(1),
        1.0;
    // Scaled back, a solution of far-out coordinates (ρ ≪ 1 or ≫ 1) can overflow.
    F = scale.matrix(frame.undo(F));
    const double l1 = scale.lambda(x(2)), l2 = scale.lambda(x(3));
    if (!F.allFinite() || !std::isfinite(l1) || !std::isfinite(l2)) continue;
    out->push_back({canonical_matrix(F), frame.swap ? l2 : l1, frame.swap ? l1 : l2});
  }
  return static_cast<int>(out->size());
}

}  // namespace

int f_l1l2_9pt(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::f_l1l2_9pt::data(), space());
  return solve_with(solver, x1, x2, true, out);
}

#if RADIALINIT_BENCHMARK_VARIANTS

int f_l1l2_9pt_unscaled(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::f_l1l2_9pt::data(), space());
  return solve_with(solver, x1, x2, false, out);
}

int f_l1l2_9pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::f_l1l2_9pt_std::data(), space());
  return solve_with(solver, x1, x2, true, out);
}

int f_l1l2_9pt_small(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::f_l1l2_9pt_small::data(), space());
  return solve_with(solver, x1, x2, true, out);
}

#endif  // RADIALINIT_BENCHMARK_VARIANTS

}  // namespace radialinit
