#include "radialinit/robust/estimate_two_view.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace radialinit {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

LambdaMode lambda_mode(const SolverInfo& s) {
  return s.single_lambda ? LambdaMode::kShared : LambdaMode::kIndependent;
}

EpipolarProblem make_problem(const Points2& x1, const Points2& x2, const SolverInfo& s,
                             const TwoViewOptions& opt) {
  EpipolarProblem p;
  p.x1 = &x1;
  p.x2 = &x2;
  p.scales = PixelScales(opt.scale1, opt.scale2);
  p.threshold_px = opt.threshold_px;
  p.msac = opt.msac;
  p.feasibility = opt.feasibility;
  p.essential = s.essential;
  p.lambda_mode = lambda_mode(s);
  p.local_opt_iterations = opt.local_opt_iterations;
  return p;
}

}  // namespace

void TwoViewOptions::check(std::size_t num_points) const {
  const SolverInfo& s = find_solver(solver);
  require(method == "ransac" || method == "kernel_voting",
          "method must be 'ransac' or 'kernel_voting', got '" + method + "'");
  require(std::isfinite(threshold_px) && threshold_px > 0.0, "threshold_px must be positive and finite");
  require(std::isfinite(scale1) && scale1 > 0.0 && std::isfinite(scale2) && scale2 > 0.0,
          "scale1 and scale2 must be positive and finite");
  require(std::isfinite(feasibility.lo) && std::isfinite(feasibility.hi) && feasibility.lo < feasibility.hi,
          "lambda_range must be a finite interval (lo < hi)");
  require(std::isfinite(feasibility.to_n1) && feasibility.to_n1 > 0.0 && std::isfinite(feasibility.to_n2) &&
              feasibility.to_n2 > 0.0,
          "lambda unit factors must be positive and finite");
  require(ransac.max_iterations >= 1, "max_iterations must be at least 1");
  require(ransac.min_iterations >= 0, "min_iterations must be non-negative");
  require(ransac.success_probability > 0.0 && ransac.success_probability < 1.0,
          "success_probability must be in (0, 1)");
  require(min_inliers >= 0, "min_inliers must be non-negative");
  require(local_opt_iterations >= 1 && refine_iterations >= 1, "refinement iterations must be at least 1");
  require(voting.num_samples >= 1, "voting_samples must be at least 1");
  require(voting.num_peaks >= 1, "voting_peaks must be at least 1");
  require(std::isfinite(voting.bandwidth) && voting.bandwidth > 0.0, "voting_bandwidth must be positive");
  require(std::isfinite(voting.grid_step) && voting.grid_step > 0.0 &&
              (feasibility.hi - feasibility.lo) / voting.grid_step <= 4000.0,
          "voting_grid_step must be positive and give at most 4000 cells per axis");
  const std::size_t need = static_cast<std::size_t>(std::max(s.num_points, 8));
  require(num_points >= need, "need at least " + std::to_string(need) + " correspondences for solver '" +
                                  solver + "', got " + std::to_string(num_points));
}

TwoViewResult estimate_two_view(const Points2& x1, const Points2& x2, const TwoViewOptions& opt) {
  require(x1.size() == x2.size(), "x1 and x2 must have the same number of points");
  opt.check(x1.size());
  const SolverInfo& solver = find_solver(opt.solver);
  const EpipolarProblem problem = make_problem(x1, x2, solver, opt);
  TwoViewResult res;
  EpipolarModel best;
  if (opt.method == "kernel_voting") {
    res.used_voting = true;
    res.voting = kernel_vote(solver, problem, opt.voting, opt.ransac.seed);
    if (!res.voting.success) return res;
    // Fixed-lambda LO-RANSAC at each voted peak; the best score wins.
    for (const Eigen::Vector2d& peak : res.voting.peaks) {
      FixedLambdaEstimator est(peak(0) / opt.feasibility.to_n1, peak(1) / opt.feasibility.to_n2, problem);
      EpipolarModel m;
      const RansacStats st = ransac(est, opt.ransac, &m);
      const int total_iterations = res.stats.iterations + st.iterations;
      if (st.score < res.stats.score) {
        res.stats = st;
        best = m;
      }
      res.stats.iterations = total_iterations;
    }
  } else {
    SolverEstimator est(solver, problem);
    res.stats = ransac(est, opt.ransac, &best);
  }
  if (!std::isfinite(res.stats.score) || res.stats.num_inliers == 0) return res;
  if (opt.final_refinement) problem.final_refine(&best, lambda_mode(solver), opt.refine_iterations);
  best.M = canonical_matrix(best.M);
  res.model = best;
  res.inlier_mask.assign(x1.size(), 0);
  const std::vector<int> in = problem.inliers(best);
  for (int i : in) res.inlier_mask[i] = 1;
  res.num_inliers = in.size();
  res.success = res.num_inliers >= static_cast<std::size_t>(std::max(opt.min_inliers, solver.num_points + 1));
  if (res.success && solver.essential) {
    res.pose = relative_pose_from_essential(best.M, x1, x2, in, best.lambda1, best.lambda2);
    res.has_pose = true;
  }
  return res;
}

}  // namespace radialinit
