#include "radialinit/robust/relative_pose.h"

namespace radialinit {

namespace {

// Depths (d1, d2) with d2 b2 = d1 R b1 + t in the least-squares sense; both
// positive means the point is in front of both cameras.
bool in_front(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const Eigen::Vector3d& b1,
              const Eigen::Vector3d& b2) {
  const Eigen::Vector3d a = R * b1;
  const double aa = a.dot(a), ab = a.dot(b2), bb = b2.dot(b2);
  const double det = aa * bb - ab * ab;
  if (!(det > 1e-14 * aa * bb)) return false;
  const double at = a.dot(t), bt = b2.dot(t);
  const double d1 = (-at * bb + ab * bt) / det;  // solves [a, -b2] [d1; d2] = -t
  const double d2 = (aa * bt - ab * at) / det;
  return d1 > 0.0 && d2 > 0.0;
}

}  // namespace

RelativePose relative_pose_from_essential(const Eigen::Matrix3d& E, const Points2& x1, const Points2& x2,
                                          const std::vector<int>& subset, double lambda1, double lambda2) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  if (U.determinant() < 0.0) U = -U;
  if (V.determinant() < 0.0) V = -V;
  Eigen::Matrix3d W;
  W << 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  const Eigen::Matrix3d Rs[2] = {U * W * V.transpose(), U * W.transpose() * V.transpose()};
  const Eigen::Vector3d t0 = U.col(2);
  RelativePose best;
  best.num_in_front = -1;
  for (const Eigen::Matrix3d& R : Rs)
    for (double sign : {1.0, -1.0}) {
      const Eigen::Vector3d t = sign * t0;
      int count = 0;
      for (int i : subset) count += in_front(R, t, lift(x1[i], lambda1), lift(x2[i], lambda2));
      if (count > best.num_in_front) best = {R, t, count};
    }
  return best;
}

}  // namespace radialinit
