// F + λ1 + λ2 from 9 correspondences (seed §4.1), 24 solutions.
// Convention u2ᵀ F u1 = 0, u_i = (x, y, 1 + λ_i r²). Two affine charts of F:
// F33 = 1 (the seed's) and, for the instances near F33 = 0 (a pure translation
// has F = [t]×), F32 = 1; the derivation of the four equations is in
// scripts/templategen/problems/f_l1l2_9pt.py and f_l1l2_9pt_f32.py (the same
// steps, over Z_p); F32 = 1 eliminates F33λ1λ2 in place of F31λ2
// (f_l1l2_9pt_f32.py), which keeps its equations at degrees 3, 3, 3, 5. The
// chart is chosen per instance from the distortion-free solution (the
// least-squares 8-point F), as in f_l_8pt, and from how near the points are to
// a solution with F33 = 0 (f33_zero_residual); near a plane or a pure rotation,
// where that estimate is not determined, both charts solve (kNearDegenerate).
// F33 = 1 solves on the 77 x 104 template inside its support box (27
// eigenpairs for 24 solutions: the spurious ones fit no sample and are
// dropped), near a plane or a pure rotation on the seed's 383 x 352. F32 = 1
// solves on its 68 x 101 support box (33 eigenpairs) where that solve looks
// whole (f32_solve_whole), else on its 280 x 304 where that one looks whole,
// else and near a plane or a pure rotation on its 485 x 461.
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Dense>

#include "radialinit/poly/elimination_template.h"
#include "radialinit/poly/phase_times.h"
#include "radialinit/poly/polynomial.h"
#include "radialinit/solvers/coordinate_scale.h"
#include "radialinit/solvers/image_frame.h"
#include "radialinit/solvers/solution_set.h"
#include "radialinit/solvers/solvers.h"
#include "radialinit/solvers/variants.h"
#include "radialinit/templates/f_l1l2_9pt.h"
#include "radialinit/templates/f_l1l2_9pt_box.h"
#include "radialinit/templates/f_l1l2_9pt_f32.h"
#include "radialinit/templates/f_l1l2_9pt_f32_box.h"
#include "radialinit/templates/f_l1l2_9pt_f32_small.h"
#if RADIALINIT_BENCHMARK_VARIANTS
#include "radialinit/templates/f_l1l2_9pt_small.h"
#include "radialinit/templates/f_l1l2_9pt_std.h"
#endif

namespace radialinit {

namespace {

using poly::MonomialSpace;
using poly::Phase;
using poly::PhaseScope;
using poly::Polynomial;

// The two charts: F33 = 1 with x = (F31, F32, λ1, λ2), and F32 = 1 with
// x = (F31, F33, λ1, λ2). `g_monomials`: the exponents of the 7 trailing
// monomials [F32λ2, F33λ1λ2, F31, F32, F33λ1, F33λ2, F33] of the epipolar
// monomial vector (the support of every g_i). `row3`: where the third row of F
// is in x (-1: the entry fixed to 1).
// `lead9`: the ninth leading monomial (F31λ2, or F33λ1λ2 for the block of
// f_l1l2_9pt_f32); `row`: the epipolar row in the chart's column order.
using EpipolarRow = Eigen::Matrix<double, 1, 16> (*)(const Point2&, const Point2&);
struct Chart {
  MonomialSpace space;
  int g_monomials[7][4];
  int row3[3];
  int lead9[4];
  EpipolarRow row;
};

Eigen::Matrix<double, 1, 16> epipolar_row(const Point2& x1, const Point2& x2);
Eigen::Matrix<double, 1, 16> epipolar_row_b(const Point2& x1, const Point2& x2);

const Chart& chart_f33() {
  static const Chart c{MonomialSpace(4, 5),
                       {{0, 1, 0, 1}, {0, 0, 1, 1}, {1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}, {0, 0, 0, 0}},
                       {0, 1, -1}, {1, 0, 0, 1}, epipolar_row};
  return c;
}

// F32 = 1 with F33λ1λ2 in the eliminated block (f_l1l2_9pt_f32.py): trailing
// [F31λ2, λ2, F31, 1, F33λ1, F33λ2, F33].
const Chart& chart_f32() {
  static const Chart c{MonomialSpace(4, 5),
                       {{1, 0, 0, 1}, {0, 0, 0, 1}, {1, 0, 0, 0}, {0, 0, 0, 0}, {0, 1, 1, 0}, {0, 1, 0, 1}, {0, 1, 0, 0}},
                       {0, -1, 1}, {0, 1, 1, 1}, epipolar_row_b};
  return c;
}

Polynomial row3_entry(const Chart& chart, int j) {
  return chart.row3[j] < 0 ? Polynomial::constant(chart.space, 1.0)
                           : Polynomial::variable(chart.space, chart.row3[j]);
}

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

// The same row with λ1λ2 (r1 r2) in the block and F31λ2 (r2 a) trailing.
Eigen::Matrix<double, 1, 16> epipolar_row_b(const Point2& x1, const Point2& x2) {
  const Eigen::Matrix<double, 1, 16> r = epipolar_row(x1, x2);
  Eigen::Matrix<double, 1, 16> row;
  row << r.head<8>(), r(10), r(8), r(9), r.tail<5>();
  return row;
}

std::vector<Polynomial> g_polynomials(const Chart& chart, const Eigen::Matrix<double, 9, 7>& G) {
  std::vector<Polynomial> g(9, Polynomial(chart.space));
  for (int i = 0; i < 9; ++i)
    for (int k = 0; k < 7; ++k) g[i][chart.space.index(chart.g_monomials[k])] = G(i, k);
  return g;
}

// The values at x of the chart's 7 trailing monomials (chart.g_monomials).
Eigen::Matrix<double, 7, 1> g_monomial_values(const Chart& chart, const double* x) {
  Eigen::Matrix<double, 7, 1> m;
  for (int k = 0; k < 7; ++k) m(k) = poly::monomial_value(chart.g_monomials[k], x, 4);
  return m;
}

// Eq 14: the degree 2, 3, 3, 5 equations (F32 = 1 with F33λ1λ2 in the block: 3, 3, 3, 5).
std::vector<Polynomial> reduced_system(const Chart& chart, const std::vector<Polynomial>& g) {
  const MonomialSpace& s = chart.space;
  const Polynomial l1 = Polynomial::variable(s, 2);
  const Polynomial f13 = -g[5], f23 = -g[7];
  const Polynomial F[9] = {-g[0], -g[1], f13, -g[2], -g[3], f23, row3_entry(chart, 0), row3_entry(chart, 1),
                           row3_entry(chart, 2)};
  Polynomial lead9(s);
  lead9[s.index(chart.lead9)] = 1.0;
  std::vector<Polynomial> eqs = {lead9 + g[8], l1 * f13 + g[4], l1 * f23 + g[6], poly::det3(F)};
  for (Polynomial& e : eqs) {
    const double m = e.max_abs();  // row scaling: comparable pivots
    if (m > 0.0) e *= 1.0 / m;
  }
  return eqs;
}

// The distortion-free solution: the least-squares 8-point F of the nine points
// (λ1 = λ2 = 0), and σ7/σ1 of its 9×9 system, which is small near a plane or
// a pure rotation (there the system's null space is three-dimensional, and F
// is not pinned down).
struct DistortionFree {
  Eigen::Matrix3d F;
  double sigma7_ratio;
};

DistortionFree undistorted_f(const Points2& x1, const Points2& x2) {
  Eigen::Matrix<double, 9, 9> A;
  for (int i = 0; i < 9; ++i) {
    const Point2 &p = x1[i], &q = x2[i];
    A.row(i) << q(0) * p(0), q(0) * p(1), q(0), q(1) * p(0), q(1) * p(1), q(1), p(0), p(1), 1.0;
  }
  // From the eigenpairs of AᵀA (a third of the SVD's time): squaring the
  // condition costs digits the chart rule does not use. σ7/σ1 ≥ 1e-3 matters,
  // and σ_k² is accurate to ~1e-16 σ1².
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(A.transpose() * A);
  const Eigen::Matrix<double, 9, 1> f = eig.eigenvectors().col(0);
  const Eigen::Matrix<double, 9, 1> s2 = eig.eigenvalues().cwiseMax(0.0);  // ascending
  const double ratio = s2(8) > 0.0 ? std::sqrt(s2(2) / s2(8)) : 0.0;
  return {Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(f.data()), ratio};
}

// The real points c (|c| = 1) of the plane conics cᵀ C1 c = cᵀ C2 c = 0 (at
// most four). In the frame c = R (x, y, 1), R a fixed generic rotation (no
// intersection at infinity), each conic is A y² + B(x) y + K(x); x is a root
// of their resultant (A1 K2 − A2 K1)² − (A1 B2 − A2 B1)(B1 K2 − B2 K1), a
// quartic, and y follows from A2·q1 − A1·q2 = 0, linear in y.
std::vector<Eigen::Vector3d> intersect_conics(const Eigen::Matrix3d& C1, const Eigen::Matrix3d& C2) {
  static const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.48, -0.6, 0.64).normalized()).toRotationMatrix();
  double A[2];
  Eigen::Vector2d B[2];  // polynomials in x, lowest degree first
  Eigen::Vector3d K[2];
  for (int k = 0; k < 2; ++k) {
    const Eigen::Matrix3d S = R.transpose() * (k == 0 ? C1 : C2) * R;
    A[k] = S(1, 1);
    B[k] << 2 * S(1, 2), 2 * S(0, 1);
    K[k] << S(2, 2), 2 * S(0, 2), S(0, 0);
  }
  const Eigen::Vector3d u = A[0] * K[1] - A[1] * K[0];
  const Eigen::Vector2d v = A[0] * B[1] - A[1] * B[0];
  Eigen::Vector4d w = Eigen::Vector4d::Zero();
  Eigen::Matrix<double, 5, 1> res = Eigen::Matrix<double, 5, 1>::Zero();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) w(i + j) += B[0](i) * K[1](j) - B[1](i) * K[0](j);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) res(i + j) += u(i) * u(j);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 4; ++j) res(i + j) -= v(i) * w(j);
  // The real roots: eigenvalues of the companion matrix of the nonzero top.
  std::vector<Eigen::Vector3d> points;
  const double big = res.cwiseAbs().maxCoeff();
  int degree = 4;
  while (degree > 0 && std::abs(res(degree)) <= 1e-12 * big) --degree;
  if (!(big > 0.0) || degree == 0 || !res.allFinite()) return points;
  using Companion = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;  // no heap
  Companion companion = Companion::Zero(degree, degree);
  for (int i = 0; i < degree; ++i) companion(0, i) = -res(degree - 1 - i) / res(degree);
  for (int i = 1; i < degree; ++i) companion(i, i - 1) = 1.0;
  const Eigen::EigenSolver<Companion> eig(companion, false);
  for (int i = 0; i < degree; ++i) {
    const std::complex<double> root = eig.eigenvalues()(i);
    const double x = root.real(), vx = v(0) + v(1) * x, ux = u(0) + x * (u(1) + x * u(2));
    if (std::abs(root.imag()) > 1e-6 * (1.0 + std::abs(x)) || !(std::abs(vx) > 0.0)) continue;
    points.push_back(R * Eigen::Vector3d(x, -ux / vx, 1.0).normalized());
  }
  return points;
}

// How far the nine points are from a solution with F33 = 0, the chart F33 =
// 1's singularity (a pure translation has F = [t]×): 0 at such an instance,
// small near one. With F33 = 0 an epipolar row has 12 monomials X = [F11, F12,
// F21, F22, F13, F13λ1, F23, F23λ1, F31, F31λ2, F32, F32λ2]; the 9 × 12 system
// leaves X = N c (N an orthonormal null basis, |c| = 1). A solution also needs
// F13λ1·F23 = F13·F23λ1 and F31λ2·F32 = F31·F32λ2 (two conics in c) and
// det F = 0: the residual is the smallest norm of those three over the conics'
// real intersections (1 without one).
double f33_zero_residual(const Points2& y1, const Points2& y2) {
  // X's monomials in epipolar_row's column order.
  constexpr int kColumns[12] = {0, 1, 2, 3, 5, 4, 7, 6, 11, 8, 12, 9};
  Eigen::Matrix<double, 12, 9> At;
  for (int i = 0; i < 9; ++i) {
    const Eigen::Matrix<double, 1, 16> row = epipolar_row(y1[i], y2[i]);
    for (int k = 0; k < 12; ++k) At(k, i) = row(kColumns[k]);
  }
  const Eigen::HouseholderQR<Eigen::Matrix<double, 12, 9>> qr(At);
  const Eigen::Matrix<double, 12, 3> N = (qr.householderQ() * Eigen::Matrix<double, 12, 12>::Identity()).rightCols<3>();
  const auto conic = [&](int p, int q, int r, int s) {  // X_p X_q − X_r X_s = cᵀ C c
    const Eigen::Matrix3d M = N.row(p).transpose() * N.row(q) - N.row(r).transpose() * N.row(s);
    return Eigen::Matrix3d(0.5 * (M + M.transpose()));
  };
  double best = 1.0;
  for (const Eigen::Vector3d& c : intersect_conics(conic(5, 6, 4, 7), conic(9, 10, 8, 11))) {
    const Eigen::Matrix<double, 12, 1> X = N * c;
    Eigen::Matrix3d F;
    F << X(0), X(1), X(4), X(2), X(3), X(6), X(8), X(10), 0.0;
    const Eigen::Vector3d r(X(5) * X(6) - X(4) * X(7), X(9) * X(10) - X(8) * X(11), F.determinant());
    if (r.allFinite()) best = std::min(best, r.norm());
  }
  return best;
}

// |F31|, |F32|, |F33| of F in the frame (its row 3; the swap transposes F, a
// quarter turn of the first image maps (F31, F32) to (-F32, F31)).
Eigen::Vector3d row3_in(const Eigen::Matrix3d& F, const ImageFrame& frame) {
  const Eigen::Vector3d r = (frame.swap ? Eigen::Vector3d(F.col(2)) : Eigen::Vector3d(F.row(2).transpose())).cwiseAbs();
  return frame.k1 & 1 ? Eigen::Vector3d(r(1), r(0), r(2)) : r;
}

// The chart F32 = 1 serves the instances whose distortion-free solution has
// |F33| below a tenth of the larger of |F31| and |F32|, and those within
// kF33ZeroResidual of a solution with F33 = 0 (f33_zero_residual): the
// estimate is biased where λ1 ≠ λ2, that test is not. Pure translations give
// 1e-13 or less (200 of 200 of tests/test_translation_charts.py's), generic
// instances 1e-7.7 or more (500 of 500; 7 % below 1e-5). With 1e-6, F33 = 1
// misses 1.0 % of that test's 600 forward motions (rotation <= 0.01), with
// 1e-5 none. Together the two send 18 % of bench_solvers.py's generic
// instances to F32 = 1 (the rule |F33| < max(|F31|, |F32|) before: 93 %);
// F33 = 1 fails none of the others (README, "Session 11").
constexpr double kChart32Below = 0.1;
constexpr double kF33ZeroResidual = 1e-5;

// Near a plane or a pure rotation (σ7/σ1 below this) the estimate does not
// tell the charts apart: scripts/bench_degenerate.py's planar sweep at
// thickness 0.001 fails 41.5 % with F33 = 1 alone and 54 % with the rule above,
// its pure rotations 40 % and 2 %. There both charts solve and their solutions
// are merged: 36 % and 1 %. σ7/σ1 < 2e-3 holds for 1 of 10 000 generic
// instances (bench_lambda_range.py's, λ in [-2, 0.5]), 75 % of that planar
// level and 92 % of the baseline sweep's 0.005 (README, rotation sweep).
constexpr double kNearDegenerate = 2e-3;

// The frame of the chart F32 = 1 and its G: the better conditioned of the two
// swap frames, each with the first image's quarter turn that puts the larger
// of |F31|, |F32| of `F0` at F32.
bool eliminate_for_f32(const Points2& y1, const Points2& y2, const Eigen::Matrix3d& F0, ImageFrame* frame,
                       Eigen::Matrix<double, 9, 7>* G) {
  double best = -1.0;
  Eigen::Matrix<double, 9, 7> Gq;
  for (int s = 0; s <= 1; ++s) {
    ImageFrame q{s == 1, 0, 0};
    const Eigen::Vector3d r = row3_in(F0, q);
    if (r(0) > r(1)) q.k1 = 1;
    double rcond = 0.0;
    if (eliminate_in_frame<9, 16>(y1, y2, chart_f32().row, q, &Gq, &rcond) && rcond > best)
      best = rcond, *G = Gq, *frame = q;
  }
  return best >= 0.0;
}

// The problem's number of solutions (seed §4.1), the most one call returns.
constexpr std::size_t kMaxSolutions = 24;

// The solutions of the chart's system for G in `frame`, appended to *out
// (those not in it already, at most kMaxSolutions in all: solution_set.h);
// returns how many of the template's real roots were dropped (not finite, or
// spurious: they fit no sample).
int solve_in_chart(const Chart& chart, const poly::TemplateSolver& solver, const Eigen::Matrix<double, 9, 7>& G,
                    const ImageFrame& frame, const CoordinateScale& scale, const Points2& x1, const Points2& x2,
                    RadialSolutions* out) {
  std::vector<Polynomial> g, eqs;
  {
    const PhaseScope phase(Phase::kReducedSystem);
    g = g_polynomials(chart, G);
    eqs = reduced_system(chart, g);
  }
  static thread_local std::vector<Eigen::VectorXd> xs;
  xs.clear();
  solver.solve(eqs, &xs);
  const PhaseScope phase(Phase::kPolish);
  const poly::NewtonPolisher newton(eqs);
  int dropped = 0;
  for (Eigen::VectorXd& x : xs) {
    newton.polish(x.data(), 4);
    // Eq 13: back-substitution of the eliminated entries, g_i = G.row(i) · m(x).
    const Eigen::Matrix<double, 7, 1> m = g_monomial_values(chart, x.data());
    Eigen::Matrix3d F;
    F << -G.row(0).dot(m), -G.row(1).dot(m), -G.row(5).dot(m), -G.row(2).dot(m), -G.row(3).dot(m),
        -G.row(7).dot(m), 0.0, 0.0, 0.0;
    for (int j = 0; j < 3; ++j) F(2, j) = chart.row3[j] < 0 ? 1.0 : x(chart.row3[j]);
    // Scaled back, a solution of far-out coordinates (ρ ≪ 1 or ≫ 1) can overflow.
    F = scale.matrix(frame.undo(F));
    const double l1 = scale.lambda(x(2)), l2 = scale.lambda(x(3));
    if (!F.allFinite() || !std::isfinite(l1) || !std::isfinite(l2)) {
      ++dropped;
      continue;
    }
    const RadialSolution sol{canonical_matrix(F), frame.swap ? l2 : l1, frame.swap ? l1 : l2};
    if (spurious(sol, x1, x2, solver.spec().dim, kMaxSolutions)) {
      ++dropped;
      continue;
    }
    append_new(sol, x1, x2, kMaxSolutions, out);
  }
  return dropped;
}

// Whether a solve of F32 = 1 on one of its fast templates can stand: it kept
// some roots, an even number (the real solutions of a real system of 24 come
// with the complex ones in conjugate pairs, so a root lost to round-off
// leaves an odd count), and it dropped no more than the template's spurious
// eigenpairs (dim - 24). On bench_solvers.py's generic instances 14 % of the
// support-box solves fail this and go to the 280 x 304, none of whose solves
// then failed it; of the box solves that pass, 1 in 10 000 instances lost its
// true root (README, "Session 15").
bool f32_solve_whole(const RadialSolutions& roots, int dropped, int template_dim) {
  return !roots.empty() && roots.size() % 2 == 0 && dropped <= template_dim - static_cast<int>(kMaxSolutions);
}

// F32 = 1 on the first of first[0 .. count) (fast templates, which lose roots
// on a few instances) whose solve is whole, else on `stable`.
void solve_f32_whole_first(const poly::TemplateSolver* const* first, int count, const poly::TemplateSolver& stable,
                           const Eigen::Matrix<double, 9, 7>& G, const ImageFrame& frame,
                           const CoordinateScale& scale, const Points2& x1, const Points2& x2, RadialSolutions* out) {
  const auto whole = [&](int i, RadialSolutions* trial) {
    const int dropped = solve_in_chart(chart_f32(), *first[i], G, frame, scale, x1, x2, trial);
    return f32_solve_whole(*trial, dropped, first[i]->spec().dim);
  };
  if (!first_standing_solve(count, whole, x1, x2, kMaxSolutions, out))
    solve_in_chart(chart_f32(), stable, G, frame, scale, x1, x2, out);
}

enum class ChartChoice { kBest, kF33 };  // kF33: the chart F33 = 1 alone (benchmark variants)

// Near a plane or a pure rotation (kNearDegenerate), F33 = 1 solves on the
// seed's template (§4.1.3, 383 x 352): there its basis selection has the more
// room, and the support-box template fails more often (bench_degenerate.py,
// planar thickness 0.001: 47 % against 36 %; README).
const poly::TemplateSolver& near_degenerate_f33_solver() {
  static const poly::TemplateSolver solver(templates::f_l1l2_9pt::data(), chart_f33().space);
  return solver;
}

// `rescale`: solve on the coordinates scaled to RMS radius 1 (coordinate_scale.h);
// `f32_solver`: the stable template of the chart F32 = 1, and `f32_box` (or
// null) its support box, tried first except near a plane or a pure rotation,
// then `f32_small` (or null).
int solve_with(const poly::TemplateSolver& f33_solver, ChartChoice choice, const poly::TemplateSolver* f32_box,
               const poly::TemplateSolver& f32_solver, const Points2& x1, const Points2& x2, bool rescale,
               RadialSolutions* out, const poly::TemplateSolver* f32_small = nullptr) {
  out->clear();
  const CoordinateScale scale(x1, x2, rescale);
  const Points2 y1 = scale.scaled(x1), y2 = scale.scaled(x2);
  Eigen::Matrix<double, 9, 7> G;
  ImageFrame frame;
  // The block holds F31λ2 but not F32λ2: the first image's quarter turn matters.
  {
    const PhaseScope phase(Phase::kElimination);
    if (!eliminate_in_best_frame<9, 16>(y1, y2, epipolar_row, TurnedImage::kFirst, &G, &frame)) return 0;
  }
  if (choice == ChartChoice::kF33) {
    solve_in_chart(chart_f33(), f33_solver, G, frame, scale, x1, x2, out);
    return static_cast<int>(out->size());
  }
  DistortionFree d;
  bool both, f32_first;
  {
    const PhaseScope phase(Phase::kChartRule);
    d = undistorted_f(y1, y2);
    const Eigen::Vector3d row3 = row3_in(d.F, frame);
    both = d.sigma7_ratio < kNearDegenerate;
    f32_first = !both && (row3(2) < kChart32Below * row3.head<2>().maxCoeff() ||
                          f33_zero_residual(y1, y2) < kF33ZeroResidual);
  }
  // The chosen chart, then the other one if `both` or if the first gave nothing.
  for (int k = 0; k < 2 && (k == 0 || both || out->empty()); ++k) {
    if ((k == 0) != f32_first) {
      solve_in_chart(chart_f33(), both ? near_degenerate_f33_solver() : f33_solver, G, frame, scale, x1, x2, out);
      continue;
    }
    ImageFrame frame32;
    Eigen::Matrix<double, 9, 7> G32;
    bool eliminated;
    {
      const PhaseScope phase(Phase::kElimination);
      eliminated = eliminate_for_f32(y1, y2, d.F, &frame32, &G32);
    }
    const poly::TemplateSolver* first[2];
    int count = 0;
    if (!both && f32_box != nullptr) {
      first[count++] = f32_box;
      if (f32_small != nullptr) first[count++] = f32_small;
    }
    if (eliminated) solve_f32_whole_first(first, count, f32_solver, G32, frame32, scale, x1, x2, out);
  }
  return static_cast<int>(out->size());
}

// F33 = 1 on the 77 x 104 template inside its support box (f_l1l2_9pt.py
// box_variant), F32 = 1 on its 485 x 461, its support box and its 280 x 304.
const poly::TemplateSolver& f33_solver() {
  static const poly::TemplateSolver solver(templates::f_l1l2_9pt_box::data(), chart_f33().space);
  return solver;
}

const poly::TemplateSolver& f32_solver() {
  static const poly::TemplateSolver solver(templates::f_l1l2_9pt_f32::data(), chart_f32().space);
  return solver;
}

const poly::TemplateSolver& f32_box_solver() {
  static const poly::TemplateSolver solver(templates::f_l1l2_9pt_f32_box::data(), chart_f32().space);
  return solver;
}

const poly::TemplateSolver& f32_small_solver() {
  static const poly::TemplateSolver solver(templates::f_l1l2_9pt_f32_small::data(), chart_f32().space);
  return solver;
}

}  // namespace

int f_l1l2_9pt(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(f33_solver(), ChartChoice::kBest, &f32_box_solver(), f32_solver(), x1, x2, true, out,
                    &f32_small_solver());
}

#if RADIALINIT_BENCHMARK_VARIANTS

int f_l1l2_9pt_unscaled(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(f33_solver(), ChartChoice::kBest, &f32_box_solver(), f32_solver(), x1, x2, false, out,
                    &f32_small_solver());
}

int f_l1l2_9pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::f_l1l2_9pt_std::data(), chart_f33().space);
  return solve_with(solver, ChartChoice::kF33, nullptr, f32_solver(), x1, x2, true, out);  // the template alone
}

int f_l1l2_9pt_small(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::f_l1l2_9pt_small::data(), chart_f33().space);
  return solve_with(solver, ChartChoice::kF33, nullptr, f32_solver(), x1, x2, true, out);  // the template alone
}

int f_l1l2_9pt_seed(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(near_degenerate_f33_solver(), ChartChoice::kF33, nullptr, f32_solver(), x1, x2, true, out);
}

int f_l1l2_9pt_chart33(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(f33_solver(), ChartChoice::kF33, nullptr, f32_solver(), x1, x2, true, out);
}

int f_l1l2_9pt_stable_chart32(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(f33_solver(), ChartChoice::kBest, nullptr, f32_solver(), x1, x2, true, out);
}

int f_l1l2_9pt_small_chart32(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(f33_solver(), ChartChoice::kBest, nullptr, f32_small_solver(), x1, x2, true, out);
}

#endif  // RADIALINIT_BENCHMARK_VARIANTS

}  // namespace radialinit
