// radialinit from C++: one minimal solve with f_l1l2_9pt, then the robust
// two-view estimator on 1000 matches with 20 % mismatches. Exits non-zero when
// a recovered λ is off, so ctest runs it as a test.
//
//   two_view_example            (ctest: example_two_view)
#include <cmath>
#include <cstdio>
#include <random>

#include "radialinit/robust/estimate_two_view.h"
#include "radialinit/solvers/solvers.h"
#include "synthetic_two_view.h"

int main() {
  std::mt19937_64 rng(2024);
  int failures = 0;

  // 1. Minimal solver: 9 noise-free correspondences in normalized coordinates
  //    x_n = (x_px - c) / s; every real solution is returned, the caller picks.
  {
    const auto p = radialinit_example::make_two_view(9, 1.0, -0.2, -0.3, 0.0, rng);
    radialinit::RadialSolutions sols;
    const int n = radialinit::f_l1l2_9pt(p.x1, p.x2, &sols);
    double best = INFINITY;
    for (const radialinit::RadialSolution& s : sols)
      best = std::fmin(best, std::fmax(std::fabs(s.lambda1 - p.lambda1), std::fabs(s.lambda2 - p.lambda2)));
    std::printf("f_l1l2_9pt: %d real solutions, closest |dlambda| = %.2e\n", n, best);
    if (!(best < 1e-6)) ++failures;
  }

  // 2. Robust estimation: LO-RANSAC over a solver, scoring in distorted pixels
  //    (scale = pixels per normalized unit), then refinement of F, λ1, λ2.
  {
    const auto p = radialinit_example::make_two_view(1000, 0.8, -0.2, -0.3, 0.5, rng);
    radialinit::TwoViewOptions opt;
    opt.solver = "f_l1l2_12pt";
    opt.threshold_px = 1.0;
    opt.scale1 = opt.scale2 = p.scale;
    opt.min_inliers = 24;
    opt.ransac.seed = 0;
    const radialinit::TwoViewResult r = radialinit::estimate_two_view(p.x1, p.x2, opt);
    std::size_t true_inliers = 0;
    for (std::size_t i = 0; i < r.inlier_mask.size(); ++i) true_inliers += r.inlier_mask[i] && p.inlier[i];
    std::printf("estimate_two_view(%s): success %d, lambda1 %.4f (true %.2f), lambda2 %.4f (true %.2f), "
                "%zu inliers (%zu true matches), %d iterations\n",
                opt.solver.c_str(), r.success, r.model.lambda1, p.lambda1, r.model.lambda2, p.lambda2,
                r.num_inliers, true_inliers, r.stats.iterations);
    if (!r.success || !(std::fabs(r.model.lambda1 - p.lambda1) < 0.02) ||
        !(std::fabs(r.model.lambda2 - p.lambda2) < 0.02))
      ++failures;
  }
  std::printf(failures ? "FAILED\n" : "OK\n");
  return failures ? 1 : 0;
}
