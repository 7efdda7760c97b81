// F + one shared λ from 8 correspondences with det F = 0 (Kukelova & Pajdla,
// CVPR 2007), 16 solutions. Convention u2ᵀ F u1 = 0, u_i = (x, y, 1 + λ r²),
// F33 = 1; the derivation of the three equations in x = (F31, F32, λ) is in
// scripts/templategen/problems/f_l_8pt.py (the same steps, over Z_p).
#include <cmath>

#include <Eigen/Dense>

#include "radialinit/poly/elimination_template.h"
#include "radialinit/poly/polynomial.h"
#include "radialinit/solvers/coordinate_scale.h"
#include "radialinit/solvers/one_lambda_epipolar.h"
#include "radialinit/solvers/solvers.h"
#include "radialinit/solvers/variants.h"
#include "radialinit/templates/f_l_8pt.h"
#if RADIALINIT_BENCHMARK_VARIANTS
#include "radialinit/templates/f_l_8pt_std.h"
#endif

namespace radialinit {

namespace {

using poly::MonomialSpace;
using poly::Polynomial;

const MonomialSpace& space() {
  static const MonomialSpace s(3, 5);
  return s;
}

// Exponents of the 7 trailing monomials [F31λ, F32λ, λ², F31, F32, λ, 1] of the
// epipolar monomial vector (one_lambda_epipolar.h), the support of every g_i;
// the leading eight are F11, F12, F21, F22, F13λ, F13, F23λ, F23.
constexpr int kGMonomials[7][3] = {{1, 0, 1}, {0, 1, 1}, {0, 0, 2}, {1, 0, 0},
                                   {0, 1, 0}, {0, 0, 1}, {0, 0, 0}};

std::vector<Polynomial> g_polynomials(const Eigen::Matrix<double, 8, 7>& G) {
  std::vector<Polynomial> g(8, Polynomial(space()));
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 7; ++k) g[i][space().index(kGMonomials[k])] = G(i, k);
  return g;
}

// The epipolar remainders λ F13 + g5, λ F23 + g7 and det F.
std::vector<Polynomial> reduced_system(const std::vector<Polynomial>& g) {
  const MonomialSpace& s = space();
  const Polynomial lambda = Polynomial::variable(s, 2);
  const Polynomial f13 = -g[5], f23 = -g[7];
  const Polynomial F[9] = {-g[0], -g[1], f13, -g[2], -g[3], f23, Polynomial::variable(s, 0),
                           Polynomial::variable(s, 1), Polynomial::constant(s, 1.0)};
  return {lambda * f13 + g[4], lambda * f23 + g[6], poly::det3(F)};
}

// Polishing iterations (Gauss-Newton on the original constraints) per solution.
constexpr int kPolishIterations = 3;

// `rescale`: solve on the coordinates scaled to RMS radius 1 (coordinate_scale.h);
// the polishing runs on them too.
int solve_with(const poly::TemplateSolver& solver, const Points2& x1, const Points2& x2,
               bool polish, bool rescale, RadialSolutions* out) {
  out->clear();
  const CoordinateScale scale(x1, x2, rescale);
  const Points2 y1 = scale.scaled(x1), y2 = scale.scaled(x2);
  Eigen::Matrix<double, 8, 7> G;
  ImageFrame frame;
  if (!eliminate_one_lambda<8>(y1, y2, &G, &frame)) return 0;
  const std::vector<Polynomial> g = g_polynomials(G);
  static thread_local std::vector<Eigen::VectorXd> xs;
  xs.clear();
  solver.solve(reduced_system(g), &xs);
  for (const Eigen::VectorXd& x : xs) {
    Eigen::Matrix3d F;
    F << -g[0].evaluate(x.data()), -g[1].evaluate(x.data()), -g[5].evaluate(x.data()),
        -g[2].evaluate(x.data()), -g[3].evaluate(x.data()), -g[7].evaluate(x.data()), x(0), x(1),
        1.0;
    F = frame.undo(F);
    if (!F.allFinite()) continue;
    double mu = x(2);
    if (polish) refine_one_lambda(y1, y2, false, kPolishIterations, &F, &mu);
    // Scaled back, a solution of far-out coordinates (ρ ≪ 1 or ≫ 1) can overflow.
    F = scale.matrix(F);
    const double lambda = scale.lambda(mu);
    if (!F.allFinite() || !std::isfinite(lambda)) continue;
    out->push_back({canonical_matrix(F), lambda, lambda});
  }
  return static_cast<int>(out->size());
}

}  // namespace

int f_l_8pt(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::f_l_8pt::data(), space());
  return solve_with(solver, x1, x2, true, true, out);
}

#if RADIALINIT_BENCHMARK_VARIANTS

int f_l_8pt_unscaled(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::f_l_8pt::data(), space());
  return solve_with(solver, x1, x2, true, false, out);
}

int f_l_8pt_unpolished(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::f_l_8pt::data(), space());
  return solve_with(solver, x1, x2, false, true, out);
}

int f_l_8pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::f_l_8pt_std::data(), space());
  return solve_with(solver, x1, x2, true, true, out);
}

#endif  // RADIALINIT_BENCHMARK_VARIANTS

}  // namespace radialinit
