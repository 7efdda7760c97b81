// Solutions gathered from more than one chart (f_l1l2_9pt, e_l_6pt): where
// both charts are regular they find the same roots, and polishing can bring
// two roots of one chart onto the same solution; each must count once, and a
// solver never returns more than its maximal number of solutions.
#pragma once

#include <cmath>
#include <cstddef>

#include "radialinit/types.h"

namespace radialinit {

// The same λ1, λ2 and (canonical) M to 1e-8, relative for the λs.
inline bool same_solution(const RadialSolution& a, const RadialSolution& b) {
  return std::abs(a.lambda1 - b.lambda1) <= 1e-8 * (1.0 + std::abs(b.lambda1)) &&
         std::abs(a.lambda2 - b.lambda2) <= 1e-8 * (1.0 + std::abs(b.lambda2)) && (a.M - b.M).norm() <= 1e-8;
}

// Σ (u2ᵀ M u1)² / (|u1|² |u2|²) over the sample, u_i = (x, y, 1 + λ_i r²): of
// two copies of one root, the one that fits the sample better.
inline double sample_residual(const RadialSolution& s, const Points2& x1, const Points2& x2) {
  double sum = 0.0;
  for (std::size_t i = 0; i < x1.size(); ++i) {
    const Eigen::Vector3d u1 = lift(x1[i], s.lambda1), u2 = lift(x2[i], s.lambda2);
    const double e = u2.dot(s.M * u1);
    sum += e * e / (u1.squaredNorm() * u2.squaredNorm());
  }
  return sum;
}

// Whether every |u2ᵀ M u1| / (|u1| |u2| |M|) of the sample and |det M| / |M|³
// are at most `tol`: a template with more eigenpairs than solutions (a
// redundant solving set, the support-box templates) also yields spurious
// roots, which fail one or the other.
inline bool fits_sample(const RadialSolution& s, const Points2& x1, const Points2& x2, double tol) {
  const double norm = s.M.norm();
  if (!(std::abs(s.M.determinant()) <= tol * norm * norm * norm)) return false;
  for (std::size_t i = 0; i < x1.size(); ++i) {
    const Eigen::Vector3d u1 = lift(x1[i], s.lambda1), u2 = lift(x2[i], s.lambda2);
    if (!(std::abs(u2.dot(s.M * u1)) <= tol * norm * u1.norm() * u2.norm())) return false;
  }
  return true;
}

// Max relative residual above which a root of a redundant template is spurious.
constexpr double kSpuriousResidual = 1e-8;

// Whether `s`, a root of a template with `template_dim` eigenpairs for a problem
// of `max_solutions`, is spurious: only a template with more eigenpairs than
// solutions has such roots, and they do not fit the sample.
inline bool spurious(const RadialSolution& s, const Points2& x1, const Points2& x2, int template_dim,
                     std::size_t max_solutions) {
  return static_cast<std::size_t>(template_dim) > max_solutions && !fits_sample(s, x1, x2, kSpuriousResidual);
}

// Appends `s` (a solution for the sample x1, x2) to *out, unless *out holds the
// same one (which `s` then replaces if it fits the sample better) or `cap`
// solutions already.
inline void append_new(const RadialSolution& s, const Points2& x1, const Points2& x2, std::size_t cap,
                       RadialSolutions* out) {
  for (RadialSolution& o : *out) {
    if (!same_solution(s, o)) continue;
    if (sample_residual(s, x1, x2) < sample_residual(o, x1, x2)) o = s;
    return;
  }
  if (out->size() < cap) out->push_back(s);
}

// A chart solved on fast templates before its stable one: solve(i, &trial)
// fills `trial` from the i-th of `count` fast templates and says whether that
// solve stands. The first that stands is added to *out (append_new, at most
// `cap` in all); false when none does (the caller then solves on its stable
// template).
template <class Solve>
bool first_standing_solve(int count, const Solve& solve, const Points2& x1, const Points2& x2, std::size_t cap,
                          RadialSolutions* out) {
  static thread_local RadialSolutions trial;
  for (int i = 0; i < count; ++i) {
    trial.clear();
    if (!solve(i, &trial)) continue;
    for (const RadialSolution& s : trial) append_new(s, x1, x2, cap, out);
    return true;
  }
  return false;
}

}  // namespace radialinit
