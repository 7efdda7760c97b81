// F + one shared λ from 8 correspondences with det F = 0 (Kukelova & Pajdla,
// CVPR 2007), 16 solutions. Convention u2ᵀ F u1 = 0, u_i = (x, y, 1 + λ r²),
// F33 = 1; the derivation of the three equations in x = (F31, F32, λ) is in
// scripts/templategen/problems/f_l_8pt.py (the same steps, over Z_p).
#include <Eigen/Dense>

#include "radialinit/poly/elimination_template.h"
#include "radialinit/poly/polynomial.h"
#include "radialinit/solvers/solvers.h"
#include "radialinit/templates/f_l_8pt.h"
#include "radialinit/templates/f_l_8pt_std.h"

namespace radialinit {

namespace {

using poly::MonomialSpace;
using poly::Polynomial;

const MonomialSpace& space() {
  static const MonomialSpace s(3, 5);
  return s;
}

// Exponents of the 7 trailing monomials [F31λ, F32λ, λ², F31, F32, λ, 1] of the
// epipolar monomial vector (the support of every g_i).
constexpr int kGMonomials[7][3] = {{1, 0, 1}, {0, 1, 1}, {0, 0, 2}, {1, 0, 0},
                                   {0, 1, 0}, {0, 0, 1}, {0, 0, 0}};

// The 8×15 epipolar system in the order [F11, F12, F21, F22, F13λ, F13, F23λ,
// F23 | F31λ, F32λ, λ², F31, F32, λ, 1], G–J eliminated: the rows of G hold
// g_1..g_8. False if the 8×8 block is singular.
bool eliminate_epipolar(const Points2& x1, const Points2& x2, Eigen::Matrix<double, 8, 7>* G) {
  Eigen::Matrix<double, 8, 15> A;
  for (int i = 0; i < 8; ++i) {
    const double a = x1[i](0), b = x1[i](1), c = x2[i](0), d = x2[i](1);
    const double r1 = a * a + b * b, r2 = c * c + d * d;
    A.row(i) << c * a, c * b, d * a, d * b, c * r1, c, d * r1, d, r2 * a, r2 * b, r1 * r2, a, b,
        r1 + r2, 1.0;
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(A.leftCols<8>());
  if (lu.rank() < 8) return false;
  *G = lu.solve(A.rightCols<7>());
  return G->allFinite();
}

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

int solve_with(const EliminationTemplate& t, const Points2& x1, const Points2& x2,
               RadialSolutions* out) {
  out->clear();
  Eigen::Matrix<double, 8, 7> G;
  if (!eliminate_epipolar(x1, x2, &G)) return 0;
  const std::vector<Polynomial> g = g_polynomials(G);
  static thread_local std::vector<Eigen::VectorXd> xs;
  xs.clear();
  const poly::TemplateSolver solver(t, space());
  solver.solve(reduced_system(g), &xs);
  for (const Eigen::VectorXd& x : xs) {
    Eigen::Matrix3d F;
    F << -g[0].evaluate(x.data()), -g[1].evaluate(x.data()), -g[5].evaluate(x.data()),
        -g[2].evaluate(x.data()), -g[3].evaluate(x.data()), -g[7].evaluate(x.data()), x(0), x(1),
        1.0;
    if (!F.allFinite()) continue;
    out->push_back({canonical_matrix(F), x(2), x(2)});
  }
  return static_cast<int>(out->size());
}

}  // namespace

int f_l_8pt(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(templates::f_l_8pt::data(), x1, x2, out);
}

int f_l_8pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(templates::f_l_8pt_std::data(), x1, x2, out);
}

}  // namespace radialinit
