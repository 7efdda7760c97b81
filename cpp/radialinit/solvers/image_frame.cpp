#include "radialinit/solvers/image_frame.h"

namespace radialinit {

namespace {

// x turned by k quarter turns counter-clockwise.
Point2 quarter_turn(const Point2& x, int k) {
  switch (k & 3) {
    case 1: return Point2(-x(1), x(0));
    case 2: return Point2(-x(0), -x(1));
    case 3: return Point2(x(1), -x(0));
    default: return x;
  }
}

Eigen::Matrix3d turn_matrix(int k) {
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  T.topLeftCorner<2, 2>() << quarter_turn(Point2(1, 0), k), quarter_turn(Point2(0, 1), k);
  return T;
}

}  // namespace

Point2 ImageFrame::first(const Points2& x1, const Points2& x2, size_t i) const {
  return quarter_turn(swap ? x2[i] : x1[i], k1);
}

Point2 ImageFrame::second(const Points2& x1, const Points2& x2, size_t i) const {
  return quarter_turn(swap ? x1[i] : x2[i], k2);
}

// With (p, q) the images in the frame's order and p' = T1 p, q' = T2 q:
// q'ᵀ M' p' = qᵀ (T2ᵀ M' T1) p, and the swap transposes.
Eigen::Matrix3d ImageFrame::undo(const Eigen::Matrix3d& M_frame) const {
  const Eigen::Matrix3d M = turn_matrix(k2).transpose() * M_frame * turn_matrix(k1);
  return swap ? Eigen::Matrix3d(M.transpose()) : M;
}

}  // namespace radialinit
