// Relative pose cam2_from_cam1 (R, t with |t| = 1) from an essential matrix
// E = [t]x R (u2^T E u1 = 0), choosing among the four decompositions the one that
// puts the most points in front of both cameras. Rays are the lifted calibrated
// points u = (x, y, 1 + lambda r^2), so fields of view beyond 180 deg are fine.
#pragma once

#include <vector>

#include "radialinit/types.h"

namespace radialinit {

struct RelativePose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  int num_in_front = 0;
};

RelativePose relative_pose_from_essential(const Eigen::Matrix3d& E, const Points2& x1, const Points2& x2,
                                          const std::vector<int>& subset, double lambda1, double lambda2);

}  // namespace radialinit
