// Shared steps of the single-λ minimal solvers with M33 = 1 (e_l_6pt, f_l_8pt):
// the epipolar system, its Gauss–Jordan elimination in a well-conditioned
// frame, and root polishing on the original constraints.
#pragma once

#include <Eigen/Dense>

#include "radialinit/types.h"

namespace radialinit {

// u2ᵀ M u1 = 0 with u_i = (x, y, 1 + λ r²) and M33 = 1 is linear in the 15
// monomials [M11, M12, M21, M22, M13λ, M13, M23λ, M23, M31λ, M32λ, λ², M31,
// M32, λ, 1]; this is one correspondence's row.
Eigen::Matrix<double, 1, 15> one_lambda_epipolar_row(const Point2& x1, const Point2& x2);

// Quarter turns of each image about the distortion centre: they keep the
// division model (r is unchanged) and M33, and map M to T2 M T1ᵀ with
// T_i = diag(R(k_i · 90°), 1), exactly in floating point.
struct QuarterTurns {
  int k1 = 0, k2 = 0;
  Point2 turn1(const Point2& x) const;
  Point2 turn2(const Point2& x) const;
  // M of the original images from M of the turned ones.
  Eigen::Matrix3d undo(const Eigen::Matrix3d& M_turned) const;
};

// Gauss–Jordan elimination of the first K columns of the K×15 epipolar system
// (rows of G: the g_i of the seed's eqs 12/18 on the last 15 − K monomials),
// in the quarter-turned frame whose leading K×K block is best conditioned
// (the elimination is where ill-conditioned samples lose their digits); the
// frame is returned in *turns. False if every block is singular.
template <int K>
bool eliminate_one_lambda(const Points2& x1, const Points2& x2, Eigen::Matrix<double, K, 15 - K>* G,
                          QuarterTurns* turns) {
  // A half turn of either image only flips the signs of leading columns, which
  // leaves the conditioning alone: one or no quarter turn per image suffices.
  Eigen::FullPivLU<Eigen::Matrix<double, K, K>> lu, best_lu;
  Eigen::Matrix<double, K, 15> A, best;
  double best_rcond = 0.0;
  for (int k1 = 0; k1 < 2; ++k1)
    for (int k2 = 0; k2 < 2; ++k2) {
      const QuarterTurns q{k1, k2};
      for (int i = 0; i < K; ++i) A.row(i) = one_lambda_epipolar_row(q.turn1(x1[i]), q.turn2(x2[i]));
      lu.compute(A.template leftCols<K>());
      const double rcond = lu.rcond();
      if (rcond > best_rcond) best_rcond = rcond, best = A, best_lu = lu, *turns = q;
    }
  if (!(best_rcond > 1e-14)) return false;
  *G = best_lu.solve(best.template rightCols<15 - K>());
  return G->allFinite();
}

// Gauss–Newton on the original constraints of a single-λ epipolar problem:
// u2ᵀ M u1 = 0 for every correspondence, det M = 0 and, when `essential`,
// 2 M Mᵀ M − trace(M Mᵀ) M = 0. The unknowns are λ and the eight entries of M
// other than its largest-magnitude one, which stays fixed: unlike M33 = 1 this
// normalisation has no singular configuration. A step is kept only while it
// lowers the residual, so a solution never gets worse; M and lambda are left
// unchanged when a step is not finite.
void refine_one_lambda(const Points2& x1, const Points2& x2, bool essential, int iterations,
                       Eigen::Matrix3d* M, double* lambda);

}  // namespace radialinit
