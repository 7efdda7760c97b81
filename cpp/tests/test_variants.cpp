// The benchmark-only solver variants (a build with -DRADIALINIT_BENCHMARK_VARIANTS=ON;
// CI builds them in its ctest build): each still finds the solution on
// noise-free instances and returns finite output on degenerate input. The
// bounds are those of the Python tests before the variants left the default
// build (tests/test_f_l1l2_9pt.py, test_e_l_6pt.py, test_f_l_8pt.py).
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include "radialinit/solvers/variants.h"
#include "test_support.h"

int main() {
  static_assert(RADIALINIT_BENCHMARK_VARIANTS, "test_variants needs -DRADIALINIT_BENCHMARK_VARIANTS=ON");
  // name -> (bound on the median log10 λ error, bound on the share above 1e-6)
  const std::map<std::string, std::pair<double, double>> bounds = {
      {"f_l1l2_9pt_small", {-10.0, 0.2}}, {"f_l1l2_9pt_std", {-10.0, 0.2}},
      {"f_l1l2_9pt_unscaled", {-10.0, 0.05}}, {"f_l_8pt_unscaled", {-12.0, 0.04}},
      {"e_l_6pt_unpolished", {-8.0, 0.2}}, {"e_l_6pt_std", {-12.0, 0.1}},
      {"e_l_6pt_tuned", {-12.0, 0.1}},     {"e_l_6pt_seed", {-12.0, 0.1}},
      {"f_l_8pt_unpolished", {-9.0, 0.12}}, {"f_l_8pt_std", {-12.0, 0.04}},
      {"f_l_8pt_chart33", {-12.0, 0.04}},   {"f_l_8pt_chart32", {-12.0, 0.04}},
      {"f_l_8pt_box", {-12.0, 0.04}},
      {"f_l1l2_9pt_chart33", {-10.0, 0.05}}, {"f_l1l2_9pt_small_chart32", {-10.0, 0.05}},
      {"f_l1l2_9pt_stable_chart32", {-10.0, 0.05}},
      {"f_l1l2_9pt_seed", {-10.0, 0.05}},
      {"e_l_6pt_chart33", {-12.0, 0.1}},    {"e_l_6pt_chart32", {-12.0, 0.1}},
      {"e_l_6pt_small_chart32", {-12.0, 0.1}}, {"e_l_6pt_both_chart32", {-12.0, 0.1}},
      {"e_l_6pt_box", {-12.0, 0.1}},        {"e_l_6pt_box_chart33", {-12.0, 0.1}},
  };
  // variants whose templates have more eigenpairs than solutions
  const std::set<std::string> redundant = {"f_l1l2_9pt_chart33", "e_l_6pt_box_chart33", "f_l_8pt_box"};
  CHECK(radialinit::benchmark_variants_built(), "benchmark_variants_built() is false");
  int seen = 0;
  for (const radialinit::SolverInfo& s : radialinit::solver_table()) {
    if (!radialinit::is_benchmark_variant(s.name)) continue;
    ++seen;
    const auto b = bounds.find(s.name);
    CHECK(b != bounds.end(), "%s: a variant without bounds here", s.name.c_str());
    if (b == bounds.end()) continue;
    const auto acc = radialinit_test::minimal_accuracy(s, 300, 11);
    std::printf("%-19s median log10 lambda error %6.2f, above 1e-6 %5.1f%%\n", s.name.c_str(), acc.median_log10,
                100 * acc.frac_above_1e6);
    CHECK(acc.contract_ok, "%s: a solution is not finite, not unit norm, or too many", s.name.c_str());
    CHECK(acc.median_log10 <= b->second.first, "%s: median log10 error %.2f", s.name.c_str(), acc.median_log10);
    CHECK(acc.frac_above_1e6 < b->second.second, "%s: %.1f%% above 1e-6", s.name.c_str(), 100 * acc.frac_above_1e6);
    CHECK(radialinit_test::degenerate_inputs_give_finite_output(s), "%s: non-finite output", s.name.c_str());
    // Templates with more eigenpairs than solutions drop the spurious roots,
    // which fit no sample (before that check: 2.7 % of f_l1l2_9pt_chart33's).
    if (redundant.count(s.name)) {
      CHECK(acc.not_fitting == 0, "%s: %d solutions do not fit their sample", s.name.c_str(), acc.not_fitting);
      // The action 1/λ's eigenvalues at 0 are roots at λ = ∞ (before they were
      // dropped, f_l_8pt_box returned |λ| up to 1e11 on these instances).
      CHECK(acc.max_abs_lambda < 1e6, "%s: a root at |λ| = %g", s.name.c_str(), acc.max_abs_lambda);
    }
  }
  CHECK(seen == static_cast<int>(bounds.size()), "%d variants in the table, %zu expected", seen, bounds.size());
  // The declarations of solvers.h are the table's functions.
  CHECK(radialinit::find_solver("f_l1l2_9pt_std").solve == &radialinit::f_l1l2_9pt_std, "f_l1l2_9pt_std");
  CHECK(radialinit::find_solver("e_l_6pt_seed").solve == &radialinit::e_l_6pt_seed, "e_l_6pt_seed");
  return radialinit_test::finish("test_variants");
}
