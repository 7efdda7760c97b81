// The frames in which the Gröbner solvers (f_l1l2_9pt, e_l_6pt, f_l_8pt) may
// work on a sample, and the choice of the best one for their first step, the
// Gauss–Jordan elimination of the epipolar system (where ill-conditioned
// samples lose their digits: a sample whose elimination block is nearly
// singular in one frame is usually well conditioned in another).
#pragma once

#include <Eigen/Dense>

#include "radialinit/types.h"

namespace radialinit {

// The images optionally swapped (M → Mᵀ, λ1 ↔ λ2), then each turned by k_i
// quarter turns about the distortion centre (M → T2 M T1ᵀ with
// T_i = diag(R(k_i · 90°), 1)). Both keep the division model (r is unchanged)
// and M33, so the chart M33 = 1, and are exact in floating point. Each frame
// puts different monomials into the eliminated block: the swap exchanges the
// roles of the two images, a quarter turn those of x and y.
struct ImageFrame {
  bool swap = false;
  int k1 = 0, k2 = 0;
  // Point i of the frame's first and second image.
  Point2 first(const Points2& x1, const Points2& x2, size_t i) const;
  Point2 second(const Points2& x1, const Points2& x2, size_t i) const;
  // M of the original images from M of the frame's.
  Eigen::Matrix3d undo(const Eigen::Matrix3d& M_frame) const;
};

// The image of the frame whose quarter turn moves monomials into or out of
// the eliminated block (the other's only permutes the block's columns and flips
// signs, which leaves its conditioning alone).
enum class TurnedImage { kNone, kFirst, kSecond };

// Gauss–Jordan elimination of the first K columns of the K×C epipolar system
// whose row for a correspondence (p, q) of the frame is row(p, q) (rows of G:
// the g_i of the seed's eqs 12/18 on the last C − K monomials), in the frame
// whose leading K×K block is best conditioned: the images swapped or not, and
// the `turned` image turned by a quarter turn or not (half turns only flip
// signs); the frame is returned in *frame. False if every block is singular.
template <int K, int C, typename Row>
bool eliminate_in_best_frame(const Points2& x1, const Points2& x2, Row row, TurnedImage turned,
                             Eigen::Matrix<double, K, C - K>* G, ImageFrame* frame) {
  Eigen::FullPivLU<Eigen::Matrix<double, K, K>> lu, best_lu;
  Eigen::Matrix<double, K, C> A, best;
  double best_rcond = 0.0;
  const int turns = turned == TurnedImage::kNone ? 1 : 2;
  for (int f = 0; f < 2 * turns; ++f) {
    const int k = f % turns;
    const ImageFrame q{f >= turns, turned == TurnedImage::kFirst ? k : 0, turned == TurnedImage::kSecond ? k : 0};
    for (int i = 0; i < K; ++i) A.row(i) = row(q.first(x1, x2, i), q.second(x1, x2, i));
    lu.compute(A.template leftCols<K>());
    const double rcond = lu.rcond();
    if (rcond > best_rcond) best_rcond = rcond, best = A, best_lu = lu, *frame = q;
  }
  if (!(best_rcond > 1e-14)) return false;
  *G = best_lu.solve(best.template rightCols<C - K>());
  return G->allFinite();
}

// The same elimination in a given frame (f_l1l2_9pt's second chart needs the
// first image's quarter turn that puts the larger of M31, M32 at M32), the
// block's reciprocal condition number in *rcond; false if the block is singular.
template <int K, int C, typename Row>
bool eliminate_in_frame(const Points2& x1, const Points2& x2, Row row, const ImageFrame& frame,
                        Eigen::Matrix<double, K, C - K>* G, double* rcond) {
  Eigen::Matrix<double, K, C> A;
  for (int i = 0; i < K; ++i) A.row(i) = row(frame.first(x1, x2, i), frame.second(x1, x2, i));
  const Eigen::FullPivLU<Eigen::Matrix<double, K, K>> lu(A.template leftCols<K>());
  *rcond = lu.rcond();
  if (!(*rcond > 1e-14)) return false;
  *G = lu.solve(A.template rightCols<C - K>());
  return G->allFinite();
}

}  // namespace radialinit
