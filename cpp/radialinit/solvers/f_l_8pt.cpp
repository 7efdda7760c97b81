// F + one shared λ from 8 correspondences with det F = 0 (Kukelova & Pajdla,
// CVPR 2007), 16 solutions. Convention u2ᵀ F u1 = 0, u_i = (x, y, 1 + λ r²).
// Two affine charts of F: F33 = 1 (the paper's) and, for the instances near
// F33 = 0 (a pure translation has F = [t]×), F32 = 1; the derivation of the
// three equations is in scripts/templategen/problems/f_l_8pt.py and
// f_l_8pt_f32.py (the same steps, over Z_p). Both charts share the epipolar
// system and its Gauss–Jordan elimination; the chart is chosen per instance
// from the distortion-free solution, which that elimination gives for free.
#include <cmath>

#include <Eigen/Dense>

#include "radialinit/poly/elimination_template.h"
#include "radialinit/poly/phase_times.h"
#include "radialinit/poly/polynomial.h"
#include "radialinit/solvers/coordinate_scale.h"
#include "radialinit/solvers/one_lambda_epipolar.h"
#include "radialinit/solvers/solution_set.h"
#include "radialinit/solvers/solvers.h"
#include "radialinit/solvers/variants.h"
#include "radialinit/templates/f_l_8pt.h"
#include "radialinit/templates/f_l_8pt_f32.h"
#if RADIALINIT_BENCHMARK_VARIANTS
#include "radialinit/templates/f_l_8pt_box.h"
#include "radialinit/templates/f_l_8pt_f32_box.h"
#include "radialinit/templates/f_l_8pt_std.h"
#endif

namespace radialinit {

namespace {

using poly::MonomialSpace;
using poly::Phase;
using poly::PhaseScope;
using poly::Polynomial;

// The two charts: F33 = 1 with x = (F31, F32, λ), and F32 = 1 with
// x = (F31, F33, λ). `g_monomials`: the exponents of the 7 trailing monomials
// [F31λ, F32λ, F33λ², F31, F32, F33λ, F33] of the epipolar monomial vector
// (one_lambda_epipolar.h), the support of every g_i; the leading eight are F11,
// F12, F21, F22, F13λ, F13, F23λ, F23. `row3`: where the third row of F is in x
// (-1: the entry fixed to 1).
struct Chart {
  MonomialSpace space;
  int g_monomials[7][3];
  int row3[3];
};

const Chart& chart_f33() {
  static const Chart c{MonomialSpace(3, 5),
                       {{1, 0, 1}, {0, 1, 1}, {0, 0, 2}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 0}},
                       {0, 1, -1}};
  return c;
}

const Chart& chart_f32() {
  static const Chart c{MonomialSpace(3, 7),
                       {{1, 0, 1}, {0, 0, 1}, {0, 1, 2}, {1, 0, 0}, {0, 0, 0}, {0, 1, 1}, {0, 1, 0}},
                       {0, -1, 1}};
  return c;
}

std::vector<Polynomial> g_polynomials(const Chart& chart, const Eigen::Matrix<double, 8, 7>& G) {
  std::vector<Polynomial> g(8, Polynomial(chart.space));
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 7; ++k) g[i][chart.space.index(chart.g_monomials[k])] = G(i, k);
  return g;
}

Polynomial row3_entry(const Chart& chart, int j) {
  return chart.row3[j] < 0 ? Polynomial::constant(chart.space, 1.0)
                           : Polynomial::variable(chart.space, chart.row3[j]);
}

// The epipolar remainders λ F13 + g5, λ F23 + g7 and det F.
std::vector<Polynomial> reduced_system(const Chart& chart, const std::vector<Polynomial>& g) {
  const Polynomial lambda = Polynomial::variable(chart.space, 2);
  const Polynomial f13 = -g[5], f23 = -g[7];
  const Polynomial F[9] = {-g[0], -g[1], f13, -g[2], -g[3], f23, row3_entry(chart, 0),
                           row3_entry(chart, 1), row3_entry(chart, 2)};
  return {lambda * f13 + g[4], lambda * f23 + g[6], poly::det3(F)};
}

// F of the chart at the solution x: the eliminated entries are g_i(x) = row i
// of G times the 7 trailing monomials at x (the g_i of g_polynomials).
Eigen::Matrix3d chart_matrix(const Chart& chart, const Eigen::Matrix<double, 8, 7>& G, const double* x) {
  Eigen::Matrix<double, 7, 1> m;
  for (int k = 0; k < 7; ++k) m(k) = poly::monomial_value(chart.g_monomials[k], x, 3);
  const Eigen::Matrix<double, 8, 1> g = G * m;
  Eigen::Matrix3d F;
  F << -g(0), -g(1), -g(5), -g(2), -g(3), -g(7), 0.0, 0.0, 0.0;
  for (int j = 0; j < 3; ++j) F(2, j) = chart.row3[j] < 0 ? 1.0 : x[chart.row3[j]];
  return F;
}

// The chart's two F unknowns at a root λ: there λ F13 + g5 = 0 and
// λ F23 + g7 = 0 are linear in them (each trailing monomial holds at most one
// of them), a 2×2 system that costs less than the eigenvector. False when it
// is singular at λ to working precision.
bool unknowns_at(const Chart& chart, const Eigen::Matrix<double, 8, 7>& G, double lambda, double* x) {
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (int k = 0; k < 7; ++k) {
    const int* e = chart.g_monomials[k];
    const double w = std::pow(lambda, e[2]);
    const Eigen::Vector2d c(w * (G(4, k) - lambda * G(5, k)), w * (G(6, k) - lambda * G(7, k)));
    if (e[0] == 1) A.col(0) += c;
    else if (e[1] == 1) A.col(1) += c;
    else b -= c;
  }
  const double det = A.determinant();
  if (!(std::abs(det) > 1e-10 * A.cwiseAbs().maxCoeff() * A.cwiseAbs().maxCoeff())) return false;
  x[0] = (b(0) * A(1, 1) - A(0, 1) * b(1)) / det;
  x[1] = (A(0, 0) * b(1) - b(0) * A(1, 0)) / det;
  x[2] = lambda;
  return std::isfinite(x[0]) && std::isfinite(x[1]);
}

// (F31 : F32 : F33) of the distortion-free solution: at λ = 0 the rows of F13λ
// and F23λ say g5 = g7 = 0, two linear equations in F31, F32 and F33 (the
// trailing monomial 1 of the chart F33 = 1).
Eigen::Vector3d undistorted_row3(const Eigen::Matrix<double, 8, 7>& G) {
  const Eigen::Vector3d a(G(4, 3), G(4, 4), G(4, 6)), b(G(6, 3), G(6, 4), G(6, 6));
  return a.cross(b);
}

// G of the images with the first one's x and y exchanged (a reflection, which
// keeps the division model): F11 ↔ F12, F21 ↔ F22, F31 ↔ F32, so that the chart
// F32 = 1 serves F31 = 1 too. The leading columns (rows of G) and the trailing
// ones (columns of G) swap in pairs.
Eigen::Matrix<double, 8, 7> reflect_first(const Eigen::Matrix<double, 8, 7>& G) {
  Eigen::Matrix<double, 8, 7> R = G;
  R.row(0).swap(R.row(1));
  R.row(2).swap(R.row(3));
  R.col(0).swap(R.col(1));
  R.col(3).swap(R.col(4));
  return R;
}

// Polishing iterations (Gauss-Newton on the original constraints) per solution.
constexpr int kPolishIterations = 3;

// The problem's number of solutions, the most one call returns.
constexpr int kMaxSolutions = 16;

// Which chart solves: the better one for the instance, or (benchmark
// variants) always the one given.
enum class ChartChoice { kBest, kF33, kF32 };

const poly::TemplateSolver& f33_solver() {
  static const poly::TemplateSolver solver(templates::f_l_8pt::data(), chart_f33().space);
  return solver;
}

const poly::TemplateSolver& f32_solver() {
  static const poly::TemplateSolver solver(templates::f_l_8pt_f32::data(), chart_f32().space);
  return solver;
}

// `f33_solver`: the template of the chart F33 = 1. The chart F32 = 1 (or, with
// the first image reflected, F31 = 1) serves the instances whose distortion-free
// solution has |F33| below the larger of |F31| and |F32|. `rescale`: solve on
// the coordinates scaled to RMS radius 1 (coordinate_scale.h); the polishing
// runs on them too.
int solve_with(const poly::TemplateSolver& f33_solver, ChartChoice choice, const Points2& x1,
               const Points2& x2, bool polish, bool rescale, RadialSolutions* out,
               const poly::TemplateSolver& f32 = f32_solver()) {
  out->clear();
  const CoordinateScale scale(x1, x2, rescale);
  const Points2 y1 = scale.scaled(x1), y2 = scale.scaled(x2);
  Eigen::Matrix<double, 8, 7> G;
  ImageFrame frame;
  {
    const PhaseScope phase(Phase::kElimination);
    if (!eliminate_one_lambda<8>(y1, y2, &G, &frame)) return 0;
  }
  bool second, reflect;
  {
    const PhaseScope phase(Phase::kChartRule);
    const Eigen::Vector3d row3 = undistorted_row3(G).cwiseAbs();
    second = choice == ChartChoice::kF32 || (choice == ChartChoice::kBest && row3(2) < row3.head<2>().maxCoeff());
    reflect = second && row3(0) > row3(1);
  }
  const Chart& chart = second ? chart_f32() : chart_f33();
  const Eigen::Matrix<double, 8, 7> Gc = reflect ? reflect_first(G) : G;
  std::vector<Polynomial> eqs;
  {
    const PhaseScope phase(Phase::kReducedSystem);
    eqs = reduced_system(chart, g_polynomials(chart, Gc));
  }
  const poly::TemplateSolver& solver = second ? f32 : f33_solver;
  const bool redundant = solver.spec().dim > kMaxSolutions;  // more eigenpairs than solutions
  static thread_local poly::TemplateSolver::Roots roots;
  if (!solver.roots(eqs, &roots)) return 0;
  Eigen::VectorXd x(3);
  for (const double root : roots.values) {
    bool linear;
    {
      const PhaseScope phase(Phase::kRootRecovery);
      linear = unknowns_at(chart, Gc, root, x.data());
    }
    if (!linear && !solver.solution_at(roots, root, &x)) continue;
    const PhaseScope phase(Phase::kPolish);
    Eigen::Matrix3d F = chart_matrix(chart, Gc, x.data());
    if (reflect) F.col(0).swap(F.col(1));
    F = frame.undo(F);
    if (!F.allFinite()) continue;
    double mu = x(2);
    if (polish) refine_one_lambda(y1, y2, false, kPolishIterations, &F, &mu);
    // Scaled back, a solution of far-out coordinates (ρ ≪ 1 or ≫ 1) can overflow.
    F = scale.matrix(F);
    const double lambda = scale.lambda(mu);
    if (!F.allFinite() || !std::isfinite(lambda)) continue;
    const RadialSolution sol{canonical_matrix(F), lambda, lambda};
    if (spurious(sol, x1, x2, solver.spec().dim, kMaxSolutions)) continue;
    if (redundant)
      append_new(sol, x1, x2, kMaxSolutions, out);  // polishing can bring a spurious root onto a true one
    else
      out->push_back(sol);
  }
  return static_cast<int>(out->size());
}

}  // namespace

int f_l_8pt(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(f33_solver(), ChartChoice::kBest, x1, x2, true, true, out);
}

#if RADIALINIT_BENCHMARK_VARIANTS

int f_l_8pt_unscaled(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(f33_solver(), ChartChoice::kBest, x1, x2, true, false, out);
}

int f_l_8pt_unpolished(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(f33_solver(), ChartChoice::kBest, x1, x2, false, true, out);
}

int f_l_8pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::f_l_8pt_std::data(), chart_f33().space);
  return solve_with(solver, ChartChoice::kBest, x1, x2, true, true, out);
}

int f_l_8pt_chart33(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(f33_solver(), ChartChoice::kF33, x1, x2, true, true, out);
}

int f_l_8pt_chart32(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(f33_solver(), ChartChoice::kF32, x1, x2, true, true, out);
}

// Both charts on the 19 x 39 templates inside their support (action 1/λ).
int f_l_8pt_box(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver f33(templates::f_l_8pt_box::data(), chart_f33().space);
  static const poly::TemplateSolver f32(templates::f_l_8pt_f32_box::data(), chart_f32().space);
  return solve_with(f33, ChartChoice::kBest, x1, x2, true, true, out, f32);
}

#endif  // RADIALINIT_BENCHMARK_VARIANTS

}  // namespace radialinit
