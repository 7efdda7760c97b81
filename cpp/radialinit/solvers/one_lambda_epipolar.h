// Shared steps of the single-λ minimal solvers with M33 = 1 (e_l_6pt, f_l_8pt):
// the epipolar system, its Gauss–Jordan elimination in a well-conditioned
// frame (image_frame.h), and root polishing on the original constraints.
#pragma once

#include <Eigen/Dense>

#include "radialinit/solvers/image_frame.h"
#include "radialinit/types.h"

namespace radialinit {

// u2ᵀ M u1 = 0 with u_i = (x, y, 1 + λ r²) and M33 = 1 is linear in the 15
// monomials [M11, M12, M21, M22, M13λ, M13, M23λ, M23, M31λ, M32λ, λ², M31,
// M32, λ, 1]; this is one correspondence's row.
Eigen::Matrix<double, 1, 15> one_lambda_epipolar_row(const Point2& x1, const Point2& x2);

// Gauss–Jordan elimination of the first K columns of the K×15 epipolar system
// in the best-conditioned frame (image_frame.h). Which quarter turn matters:
// K = 6 (e_l_6pt) eliminates M13 but not M23, so the second image's; K = 8
// (f_l_8pt) eliminates both and neither's.
template <int K>
bool eliminate_one_lambda(const Points2& x1, const Points2& x2, Eigen::Matrix<double, K, 15 - K>* G,
                          ImageFrame* frame) {
  static_assert(K == 6 || K == 8, "the single-λ solvers eliminate 6 or 8 columns");
  const TurnedImage turned = K == 6 ? TurnedImage::kSecond : TurnedImage::kNone;
  return eliminate_in_best_frame<K, 15>(x1, x2, one_lambda_epipolar_row, turned, G, frame);
}

// Gauss–Newton on the original constraints of a single-λ epipolar problem:
// u2ᵀ M u1 = 0 for every correspondence, det M = 0 and, when `essential`,
// 2 M Mᵀ M − trace(M Mᵀ) M = 0, on at most 8 pairs. The unknowns are λ and the eight entries of M
// other than its largest-magnitude one, which stays fixed: unlike M33 = 1 this
// normalisation has no singular configuration. A step is kept only while it
// lowers the residual, so a solution never gets worse; M and lambda are left
// unchanged when a step is not finite.
void refine_one_lambda(const Points2& x1, const Points2& x2, bool essential, int iterations,
                       Eigen::Matrix3d* M, double* lambda);

}  // namespace radialinit
