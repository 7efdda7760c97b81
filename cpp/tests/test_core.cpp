// radialinit_core without Python: every public solver on noise-free instances,
// the robust estimator (each model, both methods) on 1000 matches with 20 %
// mismatches, and the error paths. Seeded: the same numbers on every run.
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "radialinit/robust/estimate_two_view.h"
#include "radialinit/robust/estimate_two_view_many.h"
#include "radialinit/solvers/solvers.h"
#include "test_support.h"

using radialinit_test::failures;

namespace {

void test_f_l1l2_9pt_noise_free() {
  // One instance by hand, through the declared function (as a user calls it).
  std::mt19937_64 rng(7);
  const auto p = radialinit_example::make_two_view(9, 1.0, -0.2, -0.3, 0.0, rng);
  radialinit::RadialSolutions sols;
  const int n = radialinit::f_l1l2_9pt(p.x1, p.x2, &sols);
  double best = INFINITY;
  for (const auto& s : sols) best = std::min(best, radialinit_test::lambda_error(s, p.lambda1, p.lambda2));
  std::printf("f_l1l2_9pt on one noise-free instance: %d solutions, closest relative lambda error %.1e\n", n, best);
  CHECK(n >= 1 && n <= 24, "%d solutions", n);
  CHECK(best < 1e-8, "closest lambda error %.3g", best);
}

void test_public_solvers() {
  for (const radialinit::SolverInfo& s : radialinit::solver_table()) {
    if (radialinit::is_benchmark_variant(s.name)) continue;
    const auto acc = radialinit_test::minimal_accuracy(s, 200, 11);
    std::printf("%-12s median log10 lambda error %6.2f, above 1e-6 %5.1f%%\n", s.name.c_str(), acc.median_log10,
                100 * acc.frac_above_1e6);
    CHECK(acc.contract_ok, "%s: a solution is not finite, not unit norm, or too many", s.name.c_str());
    CHECK(acc.median_log10 <= -10.0, "%s: median log10 error %.2f", s.name.c_str(), acc.median_log10);
    CHECK(acc.frac_above_1e6 <= 0.03, "%s: %.1f%% above 1e-6", s.name.c_str(), 100 * acc.frac_above_1e6);
    CHECK(radialinit_test::degenerate_inputs_give_finite_output(s), "%s: non-finite output", s.name.c_str());
  }
}

struct EstimatorCase {
  const char* solver;
  const char* method;
  double lambda1, lambda2;
};

void test_estimators() {
  const EstimatorCase cases[] = {
      {"f_l1l2_12pt", "ransac", -0.2, -0.3},    {"f_l1l2_9pt", "ransac", -0.2, -0.3},
      {"f_l1l2_16pt", "ransac", -0.2, -0.3},    {"f_l1l2_12pt", "kernel_voting", -0.2, -0.3},
      {"f_l_9pt", "ransac", -0.3, -0.3},        {"f_l_8pt", "ransac", -0.3, -0.3},
      {"f_l_9pt", "kernel_voting", -0.3, -0.3}, {"e_l_6pt", "ransac", -0.3, -0.3},
  };
  int k = 0;
  for (const EstimatorCase& c : cases) {
    std::mt19937_64 rng(100 + k++);
    // σ = 0.5 px, τ = 1 px, 20 % mismatches.
    const auto p = radialinit_example::make_two_view(1000, 0.8, c.lambda1, c.lambda2, 0.5, rng);
    radialinit::TwoViewOptions opt;
    opt.solver = c.solver;
    opt.method = c.method;
    opt.threshold_px = 1.0;
    opt.scale1 = opt.scale2 = p.scale;  // focal = s: calibrated = normalized coordinates
    opt.min_inliers = 30;
    opt.ransac.seed = 1;
    const auto t0 = std::chrono::steady_clock::now();
    const radialinit::TwoViewResult r = radialinit::estimate_two_view(p.x1, p.x2, opt);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::size_t tp = 0, n_true = 0;
    for (std::size_t i = 0; i < p.inlier.size(); ++i) {
      tp += r.inlier_mask.size() == p.inlier.size() && r.inlier_mask[i] && p.inlier[i];
      n_true += p.inlier[i];
    }
    const double d1 = std::fabs(r.model.lambda1 - c.lambda1), d2 = std::fabs(r.model.lambda2 - c.lambda2);
    const double recall = static_cast<double>(tp) / n_true;
    const double precision = r.num_inliers ? static_cast<double>(tp) / r.num_inliers : 0.0;
    std::printf("estimate_two_view %-11s %-13s lambda (%.4f, %.4f), true (%.2f, %.2f), inliers %zu, "
                "recall %.3f, precision %.3f, %d iterations, %.0f ms\n",
                c.solver, c.method, r.model.lambda1, r.model.lambda2, c.lambda1, c.lambda2, r.num_inliers, recall,
                precision, r.stats.iterations, ms);
    CHECK(r.success, "%s %s: no success", c.solver, c.method);
    CHECK(d1 < 0.01 && d2 < 0.01, "%s %s: |dlambda| = %.4f, %.4f", c.solver, c.method, d1, d2);
    CHECK(recall > 0.9 && precision > 0.97, "%s %s: recall %.3f precision %.3f", c.solver, c.method, recall,
          precision);
    const bool single = radialinit::find_solver(c.solver).single_lambda;
    CHECK(!single || r.model.lambda1 == r.model.lambda2, "%s: lambdas differ", c.solver);
    CHECK(r.has_pose == radialinit::find_solver(c.solver).essential, "%s: pose", c.solver);
    if (r.has_pose) CHECK(std::fabs(r.pose.t.norm() - 1.0) < 1e-9, "|t| = %.6f", r.pose.t.norm());
  }
}

void test_many_matches_single_calls() {
  std::vector<radialinit::TwoViewTask> tasks;
  for (int i = 0; i < 3; ++i) {
    std::mt19937_64 rng(200 + i);
    auto p = radialinit_example::make_two_view(300, 0.8, -0.2, -0.3, 0.5, rng);
    radialinit::TwoViewTask t{p.x1, p.x2, {}};
    t.options.solver = "f_l1l2_12pt";
    t.options.scale1 = t.options.scale2 = p.scale;
    t.options.ransac.seed = i;
    tasks.push_back(t);
  }
  const auto outcomes = radialinit::estimate_two_view_many(tasks, 2);
  CHECK(outcomes.size() == tasks.size(), "%zu outcomes", outcomes.size());
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const auto one = radialinit::estimate_two_view(tasks[i].x1, tasks[i].x2, tasks[i].options);
    CHECK(outcomes[i].status == radialinit::TwoViewOutcome::Status::kDone, "problem %zu not done", i);
    CHECK(outcomes[i].result.model.lambda1 == one.model.lambda1 && outcomes[i].result.num_inliers == one.num_inliers,
          "problem %zu: threaded result differs from the single call", i);
  }
}

void test_errors() {
  bool threw = false;
  try {
    radialinit::find_solver("no_such_solver");
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  CHECK(threw, "find_solver accepted an unknown name");
  CHECK(radialinit::is_benchmark_variant("f_l1l2_9pt_std") && radialinit::is_benchmark_variant("e_l_6pt_seed") &&
            !radialinit::is_benchmark_variant("f_l1l2_9pt") && !radialinit::is_benchmark_variant("e_l_6pt"),
        "is_benchmark_variant");
  if (!radialinit::benchmark_variants_built()) {
    std::string what;
    try {
      radialinit::find_solver("e_l_6pt_tuned");
    } catch (const std::invalid_argument& e) {
      what = e.what();
    }
    CHECK(what.find("RADIALINIT_BENCHMARK_VARIANTS=ON") != std::string::npos, "message: %s", what.c_str());
  }
  for (const radialinit::SolverInfo& s : radialinit::solver_table())
    CHECK(radialinit::benchmark_variants_built() || !radialinit::is_benchmark_variant(s.name),
          "%s in the table of a build without variants", s.name.c_str());

  std::mt19937_64 rng(3);
  const auto p = radialinit_example::make_two_view(50, 1.0, -0.2, -0.3, 0.0, rng);
  radialinit::TwoViewOptions opt;
  opt.solver = "f_l1l2_12pt";
  opt.threshold_px = -1.0;
  threw = false;
  try {
    radialinit::estimate_two_view(p.x1, p.x2, opt);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  CHECK(threw, "a negative threshold was accepted");
  // Adaptive stopping with a tiny inlier ratio: the full budget, never an overflow (issue 13.0).
  CHECK(radialinit::required_iterations(0.05, 16, 0.9999, 10000) == 10000, "required_iterations");
  CHECK(radialinit::required_iterations(1.0, 9, 0.9999, 10000) == 0, "required_iterations(1)");
}

}  // namespace

int main() {
  test_f_l1l2_9pt_noise_free();
  test_public_solvers();
  test_estimators();
  test_many_matches_single_calls();
  test_errors();
  return radialinit_test::finish("test_core");
}
