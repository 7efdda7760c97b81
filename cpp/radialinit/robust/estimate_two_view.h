// Robust two-view estimation of a radial-distortion epipolar model: LO-RANSAC over
// any solver of the table, or kernel voting for lambda followed by fixed-lambda
// LO-RANSAC; then a final robust refinement of the model with its lambdas on the
// inliers, and for E solvers the relative pose.
#pragma once

#include <string>
#include <vector>

#include "radialinit/robust/epipolar_estimators.h"
#include "radialinit/robust/kernel_voting.h"
#include "radialinit/robust/ransac.h"
#include "radialinit/robust/relative_pose.h"

namespace radialinit {

struct TwoViewOptions {
  std::string solver;
  std::string method = "ransac";  // or "kernel_voting"
  double threshold_px = 1.0;      // tau, distorted pixels
  double scale1 = 1.0, scale2 = 1.0;  // pixels per solver coordinate unit (s or f)
  LambdaFeasibility feasibility;
  RansacOptions ransac;
  bool msac = true;
  bool final_refinement = true;
  int local_opt_iterations = 10;
  int refine_iterations = 50;
  int min_inliers = 0;  // success needs at least max(min_inliers, sample size + 1) inliers
  KernelVotingOptions voting;

  void check(std::size_t num_points) const;  // throws std::invalid_argument
};

struct TwoViewResult {
  bool success = false;
  EpipolarModel model;
  std::vector<char> inlier_mask;
  std::size_t num_inliers = 0;
  RansacStats stats;
  bool has_pose = false;
  RelativePose pose;
  bool used_voting = false;
  KernelVotingResult voting;
};

TwoViewResult estimate_two_view(const Points2& x1, const Points2& x2, const TwoViewOptions& opt);

}  // namespace radialinit
