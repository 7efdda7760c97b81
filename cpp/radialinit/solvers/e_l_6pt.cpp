// E + λ from 6 correspondences on calibrated coordinates (seed §4.2), 52 solutions.
// Convention u2ᵀ E u1 = 0, u_i = (x, y, 1 + λ r²), E33 = 1; the derivation of
// the eleven equations in x = (E23, E31, E32, λ) is in
// scripts/templategen/problems/e_l_6pt.py (the same steps, over Z_p). A pure
// translation has E = [t]×, E33 = 0, where this chart has no point; such
// samples take the chart E32 = 1 (or, the first image reflected, E31 = 1) of
// e_l_6pt_e32.py, on the same Gauss–Jordan elimination: alone, or beside
// E33 = 1 (which it replaces where its box solve is clean: kRatioAlsoE32).
// Each chart solves first on its 39 x 95 support box and, where the
// box drops a root or misses the chart rule's Newton motion, on its stable
// template (E33 = 1: 152 x 204; E32 = 1 alone: 843 x 741, in its second
// frame 294 x 346); on short baselines E32 = 1 takes its stable templates
// only (beside E33 = 1: 294 x 346; alone: 294 x 346, and 843 x 741 where that
// solve is not clean).
#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "radialinit/poly/elimination_template.h"
#include "radialinit/poly/phase_times.h"
#include "radialinit/poly/polynomial.h"
#include "radialinit/poly/sparse_polynomial.h"
#include "radialinit/solvers/one_lambda_epipolar.h"
#include "radialinit/solvers/solution_set.h"
#include "radialinit/solvers/solvers.h"
#include "radialinit/solvers/variants.h"
#include "radialinit/templates/e_l_6pt.h"
#include "radialinit/templates/e_l_6pt_box.h"
#include "radialinit/templates/e_l_6pt_e32.h"
#include "radialinit/templates/e_l_6pt_e32_box.h"
#include "radialinit/templates/e_l_6pt_e32_small.h"
#if RADIALINIT_BENCHMARK_VARIANTS
#include "radialinit/templates/e_l_6pt_seed.h"
#include "radialinit/templates/e_l_6pt_std.h"
#include "radialinit/templates/e_l_6pt_tuned.h"
#endif

namespace radialinit {

namespace {

using poly::MonomialSpace;
using poly::Phase;
using poly::PhaseScope;
using poly::Polynomial;

// A chart of E, x its four unknowns (λ last). `g_monomials`: the exponents in x
// of the 9 trailing monomials [E23λ, E23, E31λ, E32λ, E33λ², E31, E32, E33λ,
// E33] of the epipolar monomial vector (one_lambda_epipolar.h), the support of
// every g_i; the leading six are E11, E12, E21, E22, E13λ, E13 (eq 18), so that
// E11, E12, E13, E21, E22 = −g1, −g2, −g6, −g3, −g4 (eq 19). `own`: where
// E23, E31, E32, E33 are in x (-1: the entry fixed to 1).
struct Chart {
  MonomialSpace space;
  int own[4];
  int g_monomials[9][4];
  std::vector<int> g_index;  // the g_monomials' positions in `space`
};

Chart make_chart(int max_degree, const int (&g_monomials)[9][4], const int (&own)[4]) {
  Chart c{MonomialSpace(4, max_degree), {own[0], own[1], own[2], own[3]}, {}, {}};
  for (int k = 0; k < 9; ++k) {
    std::copy(g_monomials[k], g_monomials[k] + 4, c.g_monomials[k]);
    c.g_index.push_back(c.space.index(g_monomials[k]));
  }
  return c;
}

// E33 = 1 (e_l_6pt.py): x = (E23, E31, E32, λ), trailing monomials
// [E23λ, E23, E31λ, E32λ, λ², E31, E32, λ, 1].
const Chart& chart_e33() {
  static const Chart c = make_chart(6,
                                    {{1, 0, 0, 1}, {1, 0, 0, 0}, {0, 1, 0, 1}, {0, 0, 1, 1}, {0, 0, 0, 2},
                                     {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}, {0, 0, 0, 0}},
                                    {0, 1, 2, -1});
  return c;
}

// E32 = 1 (e_l_6pt_e32.py): x = (E23, E31, E33, λ), trailing monomials
// [E23λ, E23, E31λ, λ, E33λ², E31, 1, E33λ, E33].
const Chart& chart_e32() {
  static const Chart c = make_chart(9,
                                    {{1, 0, 0, 1}, {1, 0, 0, 0}, {0, 1, 0, 1}, {0, 0, 0, 1}, {0, 0, 1, 2},
                                     {0, 1, 0, 0}, {0, 0, 0, 0}, {0, 0, 1, 1}, {0, 0, 1, 0}},
                                    {0, 1, -1, 2});
  return c;
}

using poly::SparsePolynomial;
using poly::TermAccumulator;

std::vector<SparsePolynomial> g_polynomials(const Chart& chart, const Eigen::Matrix<double, 6, 9>& G) {
  std::vector<SparsePolynomial> g(6);
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 9; ++k)
      if (G(i, k) != 0.0) g[i].add_term(chart.space, chart.g_index[k], G(i, k));
  return g;
}

SparsePolynomial negated(SparsePolynomial p) {
  for (double& c : p.coefficient) c = -c;
  return p;
}

// E of the chart (eq 23 for E33 = 1), row-major.
std::vector<SparsePolynomial> essential_matrix(const Chart& chart, const std::vector<SparsePolynomial>& g) {
  std::vector<SparsePolynomial> E = {negated(g[0]), negated(g[1]), negated(g[5]), negated(g[2]), negated(g[3])};
  for (const int v : chart.own)
    E.push_back(v < 0 ? SparsePolynomial::constant(chart.space, 1.0) : SparsePolynomial::variable(chart.space, v));
  return E;
}

// E of the chart at its root x, from the elimination G it was built on.
Eigen::Matrix3d essential_at(const Chart& chart, const Eigen::Matrix<double, 6, 9>& G, const double* x) {
  Eigen::Matrix<double, 9, 1> m;
  for (int k = 0; k < 9; ++k) m(k) = poly::monomial_value(chart.g_monomials[k], x, 4);
  const Eigen::Matrix<double, 6, 1> g = G * m;
  Eigen::Matrix3d E;
  E << -g(0), -g(1), -g(5), -g(2), -g(3), 0.0, 0.0, 0.0, 0.0;
  for (int k = 0; k < 4; ++k) E((5 + k) / 3, (5 + k) % 3) = chart.own[k] < 0 ? 1.0 : x[chart.own[k]];
  return E;
}

// Eqs 20-22 for E (row-major, entries of either chart) and λ: the epipolar
// remainder λ E13 + g5, det E and the nine entries of 2 E Eᵀ E - trace(E Eᵀ) E.
std::vector<Polynomial> essential_system(TermAccumulator& acc, const std::vector<SparsePolynomial>& E,
                                         const SparsePolynomial& lambda, const SparsePolynomial& g5) {
  std::vector<Polynomial> out;
  acc.add_product(lambda, E[2]);
  acc.add(g5);
  out.push_back(acc.take_dense());
  out.push_back(poly::det3(acc, E.data()));
  SparsePolynomial EEt[9];
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) acc.add_product(E[3 * i + k], E[3 * j + k]);
      EEt[3 * i + j] = acc.take();
      EEt[3 * j + i] = EEt[3 * i + j];
    }
  acc.add(EEt[0]);
  acc.add(EEt[4]);
  acc.add(EEt[8]);
  const SparsePolynomial trace = acc.take();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) acc.add_product(E[3 * k + j], EEt[3 * i + k], 2.0);
      acc.add_product(E[3 * i + j], trace, -1.0);
      out.push_back(acc.take_dense());
    }
  return out;
}

// The accumulator of the chart's space, one per thread.
TermAccumulator& accumulator(const Chart& chart) {
  static thread_local TermAccumulator e33(chart_e33().space), e32(chart_e32().space);
  return &chart == &chart_e33() ? e33 : e32;
}

std::vector<Polynomial> reduced_system(const Chart& chart, const std::vector<SparsePolynomial>& g) {
  return essential_system(accumulator(chart), essential_matrix(chart, g), SparsePolynomial::variable(chart.space, 3),
                          g[4]);
}

// The problem's number of solutions (seed §4.2.1), the most one call returns.
constexpr std::size_t kMaxSolutions = 52;

// Polishing iterations (Gauss-Newton on the original constraints) per solution.
constexpr int kPolishIterations = 3;

// G of the frame with the first image's x and y exchanged (a reflection, which
// keeps the division model): E11 ↔ E12, E21 ↔ E22, E31 ↔ E32, so that the
// chart E32 = 1 serves E31 = 1 too. Rows 0-3 of G are the block's E11..E22;
// columns 2, 3 (E31λ, E32λ) and 5, 6 (E31, E32) of the trailing nine.
Eigen::Matrix<double, 6, 9> reflect_first(const Eigen::Matrix<double, 6, 9>& G) {
  Eigen::Matrix<double, 6, 9> R = G;
  R.row(0).swap(R.row(1));
  R.row(2).swap(R.row(3));
  R.col(2).swap(R.col(3));
  R.col(5).swap(R.col(6));
  return R;
}

// How close the sample is to a pure translation, and its direction. For
// E = [t]×, u2ᵀ E u1 = t · (u1 × u2) = 0 with u1 × u2 = a + λ b (a = p1 × p2,
// b = r1² e3 × p2 + r2² p1 × e3, p = (x, y, 1); b3 = 0): the 6×5 system
// [a, b1, b2] (t, λ t1, λ t2) = 0. Returns σ5 / σ1 (0 for a noise-free pure
// translation), t in *t and λ (least squares from λ t1, λ t2) in *lambda.
double translation_fit(const Points2& x1, const Points2& x2, Eigen::Vector3d* t, double* lambda) {
  Eigen::Matrix<double, 6, 5> W;
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d p1(x1[i](0), x1[i](1), 1.0), p2(x2[i](0), x2[i](1), 1.0);
    const Eigen::Vector3d b = x1[i].squaredNorm() * e3.cross(p2) + x2[i].squaredNorm() * p1.cross(e3);
    W.row(i) << p1.cross(p2).transpose(), b(0), b(1);
  }
  // Columns scaled to norm 1, so that the ratio does not depend on the units of t and λ.
  Eigen::Matrix<double, 1, 5> norms = W.colwise().norm();
  for (int k = 0; k < 5; ++k)
    if (norms(k) > 0.0) W.col(k) /= norms(k);
  // An SVD of non-finite input need not end; such a sample is not a translation (*t kept).
  if (!W.allFinite()) return 1.0;
  const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 5>> svd(W, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 5, 1> v = svd.matrixV().col(4).cwiseQuotient(norms.transpose().cwiseMax(1e-300));
  *t = v.head<3>();
  const double lateral = v(0) * v(0) + v(1) * v(1);
  *lambda = lateral > 0.0 ? (v(3) * v(0) + v(4) * v(1)) / lateral : 0.0;
  const Eigen::Matrix<double, 5, 1> s = svd.singularValues();
  return s(0) > 0.0 ? s(4) / s(0) : 1.0;
}

// Newton's method on the six constraints r_i = u2ᵀ [t]× R u1 = 0 of a motion
// (t, R, λ), |t| = 1, from the translation fit's (t, λ) and R = I: with
// v = R u1, w = u2 × t, ∂r/∂t = v × u2, ∂r/∂ω = v × w (R ← exp([ω]×) R) and
// ∂r/∂λ = r1² (u2ᵀ E)₃ + r2² (E u1)₃; a seventh row tᵀ dt = 0 keeps |t|. Near a
// translation it mostly reaches the true motion, whose E picks the chart. Returns
// whether every |r_i| ends below kMotionResidual, and E = [t]× R in *E.
constexpr int kMotionIterations = 20;
constexpr double kMotionResidual = 1e-8;
// Newton stops once every |r_i| is at round-off (of the order-1 entries of u1, u2, E).
constexpr double kMotionConverged = 1e-15;
// A box's solutions hold the Newton motion when one is within this of its
// canonical E and (relative) λ: polished roots are at round-off, so a box root
// further off than this marks a template solved at a loss of precision.
constexpr double kMotionMatch = 1e-9;

bool motion_from_translation(const Points2& x1, const Points2& x2, Eigen::Vector3d t, double lambda,
                             Eigen::Matrix3d* E, double* motion_lambda) {
  if (!(t.norm() > 0.0) || !std::isfinite(lambda)) return false;
  t.normalize();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double worst = 0.0;
  for (int iter = 0; iter <= kMotionIterations; ++iter) {
    for (int j = 0; j < 3; ++j) E->col(j) = t.cross(R.col(j));  // [t]× R
    Eigen::Matrix<double, 7, 7> J = Eigen::Matrix<double, 7, 7>::Zero();
    Eigen::Matrix<double, 7, 1> r = Eigen::Matrix<double, 7, 1>::Zero();
    worst = 0.0;
    for (int i = 0; i < 6; ++i) {
      const double s1 = x1[i].squaredNorm(), s2 = x2[i].squaredNorm();
      const Eigen::Vector3d u1(x1[i](0), x1[i](1), 1.0 + lambda * s1), u2(x2[i](0), x2[i](1), 1.0 + lambda * s2);
      const Eigen::Vector3d v = R * u1;
      r(i) = u2.dot(*E * u1);
      worst = std::max(worst, std::abs(r(i)));
      J.block<1, 3>(i, 0) = v.cross(u2).transpose();
      J.block<1, 3>(i, 3) = v.cross(u2.cross(t)).transpose();
      J(i, 6) = s1 * (u2.transpose() * *E)(2) + s2 * (*E * u1)(2);
    }
    if (iter == kMotionIterations || worst <= kMotionConverged) break;
    J.block<1, 3>(6, 0) = t.transpose();
    const Eigen::Matrix<double, 7, 1> d = J.fullPivLu().solve(-r);
    if (!d.allFinite()) return false;
    t = (t + d.head<3>()).normalized();
    const double angle = d.segment<3>(3).norm();
    if (angle > 0.0) R = Eigen::AngleAxisd(angle, d.segment<3>(3) / angle).toRotationMatrix() * R;
    lambda += d(6);
  }
  *motion_lambda = lambda;
  return worst < kMotionResidual && E->allFinite();
}

// How nearly a rotation alone explains the sample: the RMS over the points of
// |q × R p| (p, q the unit rays of u1, u2 at λ) after Gauss-Newton over
// (R, λ) from R = I, λ = 0; about the parallax left by the best rotation, small
// for a short baseline. With R ← exp([ω]×) R, ∂(q × R p)/∂ω = −[q]× [R p]×
// and ∂/∂λ = q' × R p + q × R p', with u' = (0, 0, r²) and
// (u/|u|)' = (u' − p pᵀu') / |u|.
constexpr int kRotationFitIterations = 8;

// The unit ray of x at λ and its derivative in λ.
void unit_ray(const Point2& x, double lambda, Eigen::Vector3d* p, Eigen::Vector3d* dp) {
  const Eigen::Vector3d u = lift(x, lambda), du(0.0, 0.0, x.squaredNorm());
  *p = u.normalized();
  *dp = (du - *p * p->dot(du)) / u.norm();
}

double rotation_fit_residual(const Points2& x1, const Points2& x2) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double lambda = 0.0, sum = 0.0;
  for (int iter = 0; iter <= kRotationFitIterations; ++iter) {
    Eigen::Matrix<double, 4, 4> JtJ = Eigen::Matrix<double, 4, 4>::Zero();
    Eigen::Matrix<double, 4, 1> Jtr = Eigen::Matrix<double, 4, 1>::Zero();
    sum = 0.0;
    for (std::size_t i = 0; i < x1.size(); ++i) {
      Eigen::Vector3d p, dp, q, dq;
      unit_ray(x1[i], lambda, &p, &dp);
      unit_ray(x2[i], lambda, &q, &dq);
      const Eigen::Vector3d Rp = R * p, r = q.cross(Rp);
      Eigen::Matrix<double, 3, 4> J;
      J.leftCols<3>() = -skew(q) * skew(Rp);
      J.col(3) = dq.cross(Rp) + q.cross(R * dp);
      JtJ += J.transpose() * J;
      Jtr += J.transpose() * r;
      sum += r.squaredNorm();
    }
    if (iter == kRotationFitIterations) break;
    const Eigen::Matrix<double, 4, 1> d = JtJ.ldlt().solve(-Jtr);
    if (!d.allFinite()) break;
    const double angle = d.head<3>().norm();
    if (angle > 0.0) R = Eigen::AngleAxisd(angle, d.head<3>() / angle).toRotationMatrix() * R;
    lambda += d(3);
  }
  return std::isfinite(sum) ? std::sqrt(sum / static_cast<double>(x1.size())) : 1.0;
}

// Below this rotation_fit_residual, E32 = 1 beside E33 = 1 solves on the
// 294 x 346 template and E32 = 1 alone on it or the 843 x 741, above it on the
// 39 x 95 support box (alone: box first, solve_first_clean). The box is as good
// on generic instances and fisheye λ, but fails more on short baselines
// (bench_degenerate.py, 600 per level: baseline 0.005 / 0.0005 / 0 fail 19.3 /
// 56.3 / 7.5 % with it always, 15.0 / 44.2 / 4.5 % with the 294 x 346 always
// and with this rule). At 1e-2 nearly every generic instance of
// bench_solvers.py would take the 294 x 346, at 1e-3 nearly none (README,
// "Session 12").
constexpr double kShortBaseline = 1e-3;

// Which charts solve: the ones pick_charts picks, or (benchmark variants)
// always the ones given (kBoth: E33 = 1 and the small E32 = 1).
enum class ChartChoice { kBest, kE33, kE32, kBoth };

// With the Newton motion's E (r = |E33| / max(|E31|, |E32|)): r < kRatioOnlyE32
// takes only E32 = 1 (or E31 = 1) on its stable template; r < kRatioAlsoE32
// (Newton may reach another of the 52 solutions than the true one) E33 = 1 and
// E32 = 1 beside it (the 39 x 95 box, on short baselines the 294 x 346:
// kShortBaseline), whose failures E33 = 1 covers; e_l_6pt skips E33 = 1 (and
// E32 = 1 in the other frame) where the box's E32 = 1 solve is clean
// (box_solve_clean: no root dropped, and the Newton motion held if there is one).
// Without a motion, a translation fit below kAlsoE32 takes those two (18 % of
// bench_solvers.py's generic instances, whose E32 = 1 box solve is clean for 95 %).
constexpr double kRatioOnlyE32 = 2e-2;
constexpr double kRatioAlsoE32 = 1.5e-1;
constexpr double kAlsoE32 = 4e-2;

// The charts of a sample and, for E32 = 1, in which frame (kE32Frame as it
// is, kE31Frame with the first image reflected: E31 = 1) and in which other
// one (0: none; on the small template); `fit_frame`, the translation fit's
// alone (the benchmark variants' frame).
constexpr int kE32Frame = 1, kE31Frame = 2;
struct Charts {
  ChartChoice choice;
  int frame;
  int other_frame;
  int fit_frame;
  bool moved = false;  // Newton reached a motion: (motion, motion_lambda), a solution of the sample
  Eigen::Matrix3d motion = Eigen::Matrix3d::Zero();
  double motion_lambda = 0.0;
};

// The frame of E32 = 1 for a third row E3·: the larger of |E31|, |E32| (a turn
// of the second image and the reflection keep both).
int larger_lateral(double e31, double e32) { return std::abs(e31) > std::abs(e32) ? kE31Frame : kE32Frame; }

// The charts of a sample (above). The frame: by the motion's E, and the
// translation fit's t (E3· = (−t2, t1, 0) for [t]×) the other one where they
// differ, as either can be wrong (Newton reaching another solution, a fit
// biased by the rotation).
Charts pick_charts(const Points2& x1, const Points2& x2) {
  Eigen::Vector3d t = Eigen::Vector3d::UnitX();  // the fit overwrites it
  double lambda = 0.0;
  const double fit = translation_fit(x1, x2, &t, &lambda);
  const int by_fit = larger_lateral(-t(1), t(0));
  Eigen::Matrix3d E;
  // Newton from the fit's λ, else from λ = 0: the fit reads λ from λ t1, λ t2,
  // which a forward motion makes small.
  double lambda_at_motion = 0.0;
  if (motion_from_translation(x1, x2, t, lambda, &E, &lambda_at_motion) ||
      motion_from_translation(x1, x2, t, 0.0, &E, &lambda_at_motion)) {
    const double lateral = std::max(std::abs(E(2, 0)), std::abs(E(2, 1)));
    const int by_motion = larger_lateral(E(2, 0), E(2, 1));
    const int other = by_motion == by_fit ? 0 : by_fit;
    const bool both = std::abs(E(2, 2)) < kRatioAlsoE32 * lateral;
    ChartChoice choice = both ? ChartChoice::kBoth : ChartChoice::kE33;
    if (std::abs(E(2, 2)) < kRatioOnlyE32 * lateral) choice = ChartChoice::kE32;
    return {choice, by_motion, other, by_fit, true, E, lambda_at_motion};
  }
  return {fit < kAlsoE32 ? ChartChoice::kBoth : ChartChoice::kE33, by_fit, 0, by_fit};
}

const poly::TemplateSolver& e33_solver() {
  static const poly::TemplateSolver solver(templates::e_l_6pt::data(), chart_e33().space);
  return solver;
}

const poly::TemplateSolver& e32_solver() {
  static const poly::TemplateSolver solver(templates::e_l_6pt_e32::data(), chart_e32().space);
  return solver;
}

const poly::TemplateSolver& e32_small_solver() {
  static const poly::TemplateSolver solver(templates::e_l_6pt_e32_small::data(), chart_e32().space);
  return solver;
}

const poly::TemplateSolver& e33_box_solver() {
  static const poly::TemplateSolver solver(templates::e_l_6pt_box::data(), chart_e33().space);
  return solver;
}

const poly::TemplateSolver& e32_box_solver() {
  static const poly::TemplateSolver solver(templates::e_l_6pt_e32_box::data(), chart_e32().space);
  return solver;
}

// A root's E in the chart's frame, back in the original images, polished and
// added to *out (solution_set.h).
// `template_dim`: the eigenpairs of the template the root comes from (solution_set.h spurious).
// False when the root is dropped (not finite, or spurious).
bool add_root(Eigen::Matrix3d E, double lambda, const ImageFrame& frame, const Points2& x1, const Points2& x2,
              bool polish, int template_dim, RadialSolutions* out) {
  E = frame.undo(E);
  if (!E.allFinite()) return false;
  if (polish) refine_one_lambda(x1, x2, true, kPolishIterations, &E, &lambda);
  const RadialSolution s{canonical_matrix(E), lambda, lambda};
  if (spurious(s, x1, x2, template_dim, kMaxSolutions)) return false;
  append_new(s, x1, x2, kMaxSolutions, out);
  return true;
}

// The chart's solutions on the elimination G in `frame` (for E32 = 1, with the
// first image reflected when `reflect`: E31 = 1), added to *out; returns how
// many of its roots add_root dropped.
int solve_chart(const poly::TemplateSolver& solver, const Chart& chart, const Eigen::Matrix<double, 6, 9>& G,
                 bool reflect, const ImageFrame& frame, const Points2& x1, const Points2& x2, bool polish,
                 RadialSolutions* out) {
  const Eigen::Matrix<double, 6, 9> Gf = reflect ? reflect_first(G) : G;
  std::vector<Polynomial> eqs;
  {
    const PhaseScope phase(Phase::kReducedSystem);
    eqs = reduced_system(chart, g_polynomials(chart, Gf));
  }
  static thread_local std::vector<Eigen::VectorXd> xs;
  xs.clear();
  solver.solve(eqs, &xs);
  const PhaseScope phase(Phase::kPolish);
  int dropped = 0;
  for (const Eigen::VectorXd& x : xs) {
    Eigen::Matrix3d E = essential_at(chart, Gf, x.data());
    if (reflect) E.col(0).swap(E.col(1));
    if (!add_root(E, x(3), frame, x1, x2, polish, solver.spec().dim, out)) ++dropped;
  }
  return dropped;
}

// Whether *out holds the motion E (up to scale) with its λ.
bool holds_motion(const RadialSolutions& out, const Eigen::Matrix3d& E, double lambda) {
  const Eigen::Matrix3d unit = canonical_matrix(E);
  for (const RadialSolution& s : out)
    if (std::abs(s.lambda1 - lambda) <= kMotionMatch * (1.0 + std::abs(lambda)) &&
        std::min((s.M - unit).norm(), (s.M + unit).norm()) <= kMotionMatch)
      return true;
  return false;
}

// Whether a box solve can stand: it dropped no root and, where the chart rule
// found a Newton motion, its roots hold it.
bool box_solve_clean(int dropped, const Charts& charts, const RadialSolutions& roots) {
  return dropped == 0 && (!charts.moved || holds_motion(roots, charts.motion, charts.motion_lambda));
}

// A template to solve a chart on, in the frame of the first image or
// reflected (E32 = 1 then stands for E31 = 1).
struct Attempt {
  const poly::TemplateSolver* solver;
  bool reflect;
};

// The chart on the first of first[0 .. count) whose solve is clean
// (box_solve_clean), else on `last` (reflected if `reflect`): the faster
// templates first (a support box, which loses roots near degenerate samples;
// a smaller stable template), each only where the one before it was not clean.
void solve_first_clean(const Attempt* first, int count, const poly::TemplateSolver& last, bool reflect,
                       const Chart& chart, const Charts& charts, const Eigen::Matrix<double, 6, 9>& G,
                       const ImageFrame& frame, const Points2& x1, const Points2& x2, bool polish,
                       RadialSolutions* out) {
  const auto clean = [&](int i, RadialSolutions* trial) {
    const int dropped = solve_chart(*first[i].solver, chart, G, first[i].reflect, frame, x1, x2, polish, trial);
    return box_solve_clean(dropped, charts, *trial);
  };
  if (!first_standing_solve(count, clean, x1, x2, kMaxSolutions, out))
    solve_chart(last, chart, G, reflect, frame, x1, x2, polish, out);
}

// The charts `choice` (kBest: pick_charts) on the sample. `solver`: the
// template of E33 = 1, after `box33` (solve_first_clean) when given;
// `solver32`: of E32 = 1 alone, after `beside33` when the chart rule found a
// motion and the baseline is not short, else after `small32` when given;
// `beside33`: of E32 = 1 beside E33 = 1, and `beside_short` in its place on
// short baselines (kShortBaseline) and for the other frame of E32 = 1 alone
// (after `beside33`, as in the first frame).
// With `box33`, a clean `beside33` solve (kRatioAlsoE32) replaces E33 = 1 and
// the other frame's solve.
int solve_with(const poly::TemplateSolver& solver, ChartChoice choice, const Points2& x1, const Points2& x2,
               bool polish, RadialSolutions* out, const poly::TemplateSolver& solver32 = e32_solver(),
               const poly::TemplateSolver& beside33 = e32_box_solver(),
               const poly::TemplateSolver& beside_short = e32_small_solver(),
               const poly::TemplateSolver* box33 = nullptr, const poly::TemplateSolver* small32 = nullptr) {
  out->clear();
  Eigen::Matrix<double, 6, 9> G;
  ImageFrame frame;
  {
    const PhaseScope phase(Phase::kElimination);
    if (!eliminate_one_lambda<6>(x1, x2, &G, &frame)) return 0;
  }
  Charts charts{choice, kE32Frame, 0, kE32Frame};
  if (choice != ChartChoice::kE33) {
    const PhaseScope phase(Phase::kChartRule);
    const Charts picked = pick_charts(x1, x2);
    charts = choice == ChartChoice::kBest ? picked : Charts{choice, picked.fit_frame, 0, picked.fit_frame};
  }
  if (charts.choice != ChartChoice::kE33) {
    bool short_baseline = true;
    if (&beside33 != &beside_short && (charts.choice == ChartChoice::kBoth || charts.moved)) {
      const PhaseScope phase(Phase::kChartRule);
      short_baseline = rotation_fit_residual(x1, x2) < kShortBaseline;
    }
    const poly::TemplateSolver* beside = short_baseline ? &beside_short : &beside33;
    const bool reflect = charts.frame == kE31Frame;
    // E32 = 1 on `stable` in a frame; alone, with a motion and not on a short
    // baseline, on the box first, in either frame, else on `small32` before
    // `solver32` (solve_first_clean); with `small32`, that first template
    // again in the other frame (E31 = 1) before `solver32`. Not the 294 x 346
    // between the box and the 843 x 741: 7 % faster, but near a plane it
    // passes as clean where it misses the root (bench_degenerate.py,
    // thickness 0: 25 against 22 of 600).
    const bool alone_box_first = charts.choice != ChartChoice::kBoth && !short_baseline && charts.moved;
    const auto solve_e32 = [&](const poly::TemplateSolver& stable, bool in_reflected) {
      const bool before_large = small32 != nullptr && &stable == &solver32;
      Attempt first[2];
      int count = 0;
      if (alone_box_first) first[count++] = {&beside33, in_reflected};
      else if (before_large) first[count++] = {small32, in_reflected};
      if (count > 0 && before_large) first[count++] = {first[0].solver, !in_reflected};
      solve_first_clean(first, count, stable, in_reflected, chart_e32(), charts, G, frame, x1, x2, polish, out);
    };
    bool clean_beside = false;  // E32 = 1 on the box beside E33 = 1, clean
    if (charts.choice == ChartChoice::kBoth) {
      const int dropped = solve_chart(*beside, chart_e32(), G, reflect, frame, x1, x2, polish, out);
      clean_beside = box33 != nullptr && !short_baseline && box_solve_clean(dropped, charts, *out);
    } else {
      solve_e32(solver32, reflect);
    }
    const poly::TemplateSolver& other = charts.choice == ChartChoice::kBoth ? *beside : beside_short;
    if (charts.other_frame != 0 && !clean_beside) solve_e32(other, charts.other_frame == kE31Frame);
    if (charts.choice == ChartChoice::kE32 || clean_beside) return static_cast<int>(out->size());
  }
  const Attempt box{box33, false};
  solve_first_clean(&box, box33 != nullptr ? 1 : 0, solver, false, chart_e33(), charts, G, frame, x1, x2, polish,
                    out);
  return static_cast<int>(out->size());
}

}  // namespace

int e_l_6pt(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(e33_solver(), ChartChoice::kBest, x1, x2, true, out, e32_solver(), e32_box_solver(),
                    e32_small_solver(), &e33_box_solver(), &e32_small_solver());
}

#if RADIALINIT_BENCHMARK_VARIANTS

int e_l_6pt_unpolished(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(e33_solver(), ChartChoice::kBest, x1, x2, false, out);
}

int e_l_6pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::e_l_6pt_std::data(), chart_e33().space);
  return solve_with(solver, ChartChoice::kBest, x1, x2, true, out);
}

int e_l_6pt_tuned(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::e_l_6pt_tuned::data(), chart_e33().space);
  return solve_with(solver, ChartChoice::kBest, x1, x2, true, out);
}

int e_l_6pt_seed(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  static const poly::TemplateSolver solver(templates::e_l_6pt_seed::data(), chart_e33().space);
  return solve_with(solver, ChartChoice::kBest, x1, x2, true, out);
}

int e_l_6pt_chart33(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(e33_solver(), ChartChoice::kE33, x1, x2, true, out);
}

int e_l_6pt_chart32(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(e33_solver(), ChartChoice::kE32, x1, x2, true, out);
}

int e_l_6pt_small_chart32(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(e33_solver(), ChartChoice::kE32, x1, x2, true, out, e32_small_solver());
}

int e_l_6pt_both_chart32(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(e33_solver(), ChartChoice::kBoth, x1, x2, true, out, e32_solver(), e32_small_solver());
}

// e_l_6pt_box: the 39 x 95 templates for E33 = 1 and for E32 = 1 beside it,
// every time; E32 = 1 alone stays on its 843 x 741.
int e_l_6pt_box(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(e33_box_solver(), ChartChoice::kBest, x1, x2, true, out, e32_solver(), e32_box_solver(),
                    e32_box_solver());
}

int e_l_6pt_box_chart33(const Points2& x1, const Points2& x2, RadialSolutions* out) {
  return solve_with(e33_box_solver(), ChartChoice::kE33, x1, x2, true, out);
}

#endif  // RADIALINIT_BENCHMARK_VARIANTS

}  // namespace radialinit
