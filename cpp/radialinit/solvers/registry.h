// The table of minimal and non-minimal solvers, read by the bindings (one
// Python function and one batch function per entry) and by the estimators.
#pragma once

#include <string>
#include <vector>

#include "radialinit/types.h"

namespace radialinit {

using SolverFn = int (*)(const Points2& x1, const Points2& x2, RadialSolutions* out);

struct SolverInfo {
  std::string name;     // e.g. "f_l1l2_9pt"
  int num_points;       // sample size (minimal number for least-squares solvers)
  bool least_squares;   // accepts more than num_points correspondences
  int max_solutions;    // upper bound on the number of returned solutions
  bool essential;       // true: M is E on calibrated coordinates; false: F
  bool single_lambda;   // lambda1 == lambda2 by construction (f_l_*, e_l_*)
  SolverFn solve;
  std::string doc;
};

// Every solver of this build: the public ones, and the benchmark-only variants when
// built with -DRADIALINIT_BENCHMARK_VARIANTS=ON.
const std::vector<SolverInfo>& solver_table();
const SolverInfo& find_solver(const std::string& name);  // throws std::invalid_argument

// Whether this build has the benchmark-only variants (CMake option
// RADIALINIT_BENCHMARK_VARIANTS; solvers/variants.h).
bool benchmark_variants_built();
// The name suffixes of the benchmark-only variants (_std, _seed, _tuned, ...),
// and whether `name` ends in one of them, built or not.
const std::vector<std::string>& benchmark_variant_suffixes();
bool is_benchmark_variant(const std::string& name);

}  // namespace radialinit
