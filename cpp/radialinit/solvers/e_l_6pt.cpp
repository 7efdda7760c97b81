// E + λ from 6 correspondences on calibrated coordinates (seed §4.2), 52 solutions.
// Convention u2ᵀ E u1 = 0, u_i = (x, y, 1 + λ r²), E33 = 1; the derivation of
// the eleven equations in x = (E23, E31, E32, λ) is in
// scripts/templategen/problems/e_l_6pt.py (the same steps, over Z_p).
#include <Eigen/Dense>

#include "radialinit/poly/elimination_template.h"
#include "radialinit/poly/polynomial.h"
#include "radialinit/solvers/one_lambda_epipolar.h"
#include "radialinit/solvers/solvers.h"
#include "radialinit/solvers/variants.h"
#include "radialinit/templates/e_l_6pt.h"
#if RADIALINIT_BENCHMARK_VARIANTS
#include "radialinit/templates/e_l_6pt_seed.h"
#include "radialinit/templates/e_l_6pt_std.h"
#include "radialinit/templates/e_l_6pt_tuned.h"
#endif

namespace radialinit {

namespace {

using poly::MonomialSpace;
using poly::Polynomial;

const MonomialSpace& space() {
  static const MonomialSpace s(4, 6);
  return s;
}

// Exponents of the 9 trailing monomials [E23λ, E23, E31λ, E32λ, λ², E31, E32, λ, 1]
// of the epipolar monomial vector (one_lambda_epipolar.h), the support of every
// g_i; the leading six are E11, E12, E21, E22, E13λ, E13 (eq 18).
constexpr int kGMonomials[9][4] = {{1, 0, 0, 1}, {1, 0, 0, 0}, {0, 1, 0, 1}, {0, 0, 1, 1}, {0, 0, 0, 2},
                                   {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}, {0, 0, 0, 0}};

std::vector<Polynomial> g_polynomials(const Eigen::Matrix<double, 6, 9>& G) {
  static const std::vector<int> index = [] {
    std::vector<int> v;
    for (const auto& m : kGMonomials) v.push_back(space().index(m));
    return v;
  }();
  std::vector<Polynomial> g(6, Polynomial(space()));
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 9; ++k) g[i][index[k]] = G(i, k);
  return g;
}

// E of eq 23 (row-major), in our convention.
std::vector<Polynomial> essential_matrix(const std::vector<Polynomial>& g) {
  const MonomialSpace& s = space();
  return {-g[0], -g[1], -g[5], -g[2], -g[3], Polynomial::variable(s, 0),
          Polynomial::variable(s, 1), Polynomial::variable(s, 2), Polynomial::constant(s, 1.0)};
}

// Eqs 20-22: the epipolar remainder, det E and the nine entries of
// 2 E Eᵀ E - trace(E Eᵀ) E.
std::vector<Polynomial> reduced_system(const std::vector<Polynomial>& g) {
  const std::vector<Polynomial> E = essential_matrix(g);
  const Polynomial lambda = Polynomial::variable(space(), 3);
  std::vector<Polynomial> out = {lambda * E[2] + g[4], poly::det3(E.data())};
  std::vector<Polynomial> EEt;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EEt.push_back(E[3 * i] * E[3 * j] + E[3 * i + 1] * E[3 * j + 1] + E[3 * i + 2] * E[3 * j + 2]);
  const Polynomial trace = EEt[0] + EEt[4] + EEt[8];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      // The sparse factor (an entry of E, at most 9 terms) first: Polynomial
      // products loop over the left factor's nonzero terms.
      out.push_back(2.0 * (E[j] * EEt[3 * i] + E[3 + j] * EEt[3 * i + 1] + E[6 + j] * EEt[3 * i + 2]) -
                    E[3 * i + j] * trace);
  return out;
}

// Polishing iterations (Gauss-Newton on the original constraints) per solution.
constexpr int kPolishIterations = 3;

int solve_with(const poly::TemplateSolver& solver, const Points2& x1, const Points2& x2,
               bool polish, RadialSolutions* out) {
  out->clear();
  Eigen::Matrix<double, 6, 9> G;
  ImageFrame frame;
  if (!eliminate_one_lambda<6>(x1, x2, &G, &frame)) return 0;
  const std::vector<Polynomial> g = g_polynomials(G);
  static thread_local std::vector<Eigen::VectorXd> xs;
  xs.clear();
  solver.solve(reduced_system(g), &xs);
  for (const Eigen::VectorXd& x : xs) {
    // Eq 19: back-substitution of the eliminated entries.
    Eigen::Matrix3d E;
    E << -g[0].evaluate(x.data()), -g[1].evaluate(x.data()), -g[5].evaluate(x.data()),
        -g[2].evaluate(x.data()), -g[3].evaluate(x.data()), x(0), x(1), x(2), 1.0;
    E = frame.undo(E);
    if (!E.allFinite()) continue;
    double lambda = x(3);
    if (polish) refine_one_lambda(x1, x2, true, kPolishIterations, &E, &lambda);
    out->push_back({canonical_matrix(E), lambda, lambda});
  }
  return static_cast<int>(out->size());
}

}  // namespace

int e_l_6pt(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::e_l_6pt::data(), space());
  return solve_with(solver, x1, x2, true, out);
}

#if RADIALINIT_BENCHMARK_VARIANTS

int e_l_6pt_unpolished(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::e_l_6pt::data(), space());
  return solve_with(solver, x1, x2, false, out);
}

int e_l_6pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::e_l_6pt_std::data(), space());
  return solve_with(solver, x1, x2, true, out);
}

int e_l_6pt_tuned(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::e_l_6pt_tuned::data(), space());
  return solve_with(solver, x1, x2, true, out);
}

int e_l_6pt_seed(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::e_l_6pt_seed::data(), space());
  return solve_with(solver, x1, x2, true, out);
}

#endif  // RADIALINIT_BENCHMARK_VARIANTS

}  // namespace radialinit
