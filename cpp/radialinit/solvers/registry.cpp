#include "radialinit/solvers/registry.h"

#include <stdexcept>

#include "radialinit/solvers/solvers.h"
#include "radialinit/solvers/variants.h"

namespace radialinit {

const std::vector<SolverInfo>& solver_table() {
  // {name, num_points, least_squares, max_solutions, essential, single_lambda, fn, doc}
  static const std::vector<SolverInfo> table = {
      {"f_l1l2_9pt", 9, false, 24, false, false, f_l1l2_9pt,
       "F + lambda1 + lambda2, minimal 9-point Groebner-basis solver (seed 4.1): F33 = 1 on the 88x104 template inside its support box; F32 = 1 where F33 is small (the 68x101 support box, the 485x461 template where that solve is not whole); both charts near a plane or a pure rotation, then on the 383x352 and the 485x461"},
#if RADIALINIT_BENCHMARK_VARIANTS
      {"f_l1l2_9pt_unscaled", 9, false, 24, false, false, f_l1l2_9pt_unscaled,
       "f_l1l2_9pt without the per-instance rescaling of the coordinates; for benchmarking"},
      {"f_l1l2_9pt_small", 9, false, 24, false, false, f_l1l2_9pt_small,
       "f_l1l2_9pt on a reduced template (greedy row removal), basis selection; for benchmarking"},
      {"f_l1l2_9pt_chart33", 9, false, 24, false, false, f_l1l2_9pt_chart33,
       "f_l1l2_9pt always in the chart F33 = 1 (singular for pure translation); for benchmarking"},
      {"f_l1l2_9pt_seed", 9, false, 24, false, false, f_l1l2_9pt_seed,
       "f_l1l2_9pt in the chart F33 = 1 alone on the seed's template (4.1.3, 383x352); for benchmarking"},
      {"f_l1l2_9pt_stable_chart32", 9, false, 24, false, false, f_l1l2_9pt_stable_chart32,
       "f_l1l2_9pt with the chart F32 = 1 always on its 485x461 template (no support box first); for benchmarking"},
      {"f_l1l2_9pt_small_chart32", 9, false, 24, false, false, f_l1l2_9pt_small_chart32,
       "f_l1l2_9pt with the chart F32 = 1 on its reduced template (greedy row removal, 283x307); for benchmarking"},
      {"f_l1l2_9pt_std", 9, false, 24, false, false, f_l1l2_9pt_std,
       "f_l1l2_9pt on a reduced template with a fixed (standard) basis; for benchmarking"},
#endif
      {"f_l1l2_16pt", 16, true, 1, false, false, f_l1l2_16pt,
       "F, lambda1, lambda2 from >= 16 points, linear least squares (seed 6.1.3 (iv))."},
      {"f_l1l2_12pt", 12, true, 4, false, false, f_l1l2_12pt,
       "F, lambda1, lambda2 from 12 points, generalized eigenvalue problem (seed 5, Eq. 26); "
       "from more points, its least-squares minimum of the algebraic error."},
      {"f_l_9pt", 9, true, 6, false, true, f_l_9pt,
       "F and one lambda from 9 points, Fitzgibbon's quadratic eigenvalue problem; "
       "from more points, its least-squares minimum of the algebraic error."},
      {"e_l_6pt", 6, false, 52, true, true, e_l_6pt,
       "E + lambda, minimal 6-point Groebner-basis solver (seed 4.2) on calibrated coordinates: reduced template, basis selection, polished roots"},
#if RADIALINIT_BENCHMARK_VARIANTS
      {"e_l_6pt_unpolished", 6, false, 52, true, true, e_l_6pt_unpolished,
       "e_l_6pt without the final Gauss-Newton polishing of each solution; for benchmarking"},
      {"e_l_6pt_std", 6, false, 52, true, true, e_l_6pt_std,
       "e_l_6pt with a fixed (standard) basis instead of basis selection; for benchmarking"},
      {"e_l_6pt_tuned", 6, false, 52, true, true, e_l_6pt_tuned,
       "e_l_6pt on the seed's fine-tuned template (4.2.2), basis selection; for benchmarking"},
      {"e_l_6pt_seed", 6, false, 52, true, true, e_l_6pt_seed,
       "e_l_6pt on the seed's degree-8 template (4.2.2), basis selection; for benchmarking"},
      {"e_l_6pt_chart33", 6, false, 52, true, true, e_l_6pt_chart33,
       "e_l_6pt always in the chart E33 = 1 (singular for pure translation); for benchmarking"},
      {"e_l_6pt_chart32", 6, false, 52, true, true, e_l_6pt_chart32,
       "e_l_6pt always in the chart E32 = 1 (E31 = 1 when larger); for benchmarking"},
      {"e_l_6pt_small_chart32", 6, false, 52, true, true, e_l_6pt_small_chart32,
       "e_l_6pt_chart32 on the reduced template e_l_6pt_e32_small; for benchmarking"},
      {"e_l_6pt_both_chart32", 6, false, 52, true, true, e_l_6pt_both_chart32,
       "e_l_6pt always in both charts E33 = 1 and E32 = 1; for benchmarking"},
      {"e_l_6pt_box", 6, false, 52, true, true, e_l_6pt_box,
       "e_l_6pt on the 39 x 95 templates inside the system's support (action 1/lambda); for benchmarking"},
      {"e_l_6pt_box_chart33", 6, false, 52, true, true, e_l_6pt_box_chart33,
       "e_l_6pt_box always in the chart E33 = 1; for benchmarking"},
#endif
      {"f_l_8pt", 8, false, 16, false, true, f_l_8pt,
       "F + lambda with det F = 0, minimal 8-point Groebner-basis solver (Kukelova & Pajdla 2007): reduced template, basis selection, polished roots"},
#if RADIALINIT_BENCHMARK_VARIANTS
      {"f_l_8pt_unscaled", 8, false, 16, false, true, f_l_8pt_unscaled,
       "f_l_8pt without the per-instance rescaling of the coordinates; for benchmarking"},
      {"f_l_8pt_unpolished", 8, false, 16, false, true, f_l_8pt_unpolished,
       "f_l_8pt without the final Gauss-Newton polishing of each solution; for benchmarking"},
      {"f_l_8pt_std", 8, false, 16, false, true, f_l_8pt_std,
       "f_l_8pt with a fixed (standard) basis instead of basis selection; for benchmarking"},
      {"f_l_8pt_chart33", 8, false, 16, false, true, f_l_8pt_chart33,
       "f_l_8pt always in the chart F33 = 1 (singular for pure translation); for benchmarking"},
      {"f_l_8pt_chart32", 8, false, 16, false, true, f_l_8pt_chart32,
       "f_l_8pt always in the chart F32 = 1 (F31 = 1 when larger); for benchmarking"},
      {"f_l_8pt_box", 8, false, 16, false, true, f_l_8pt_box,
       "f_l_8pt with both charts on the 19x39 templates inside their support (action 1/lambda); for benchmarking"},
#endif
  };
  return table;
}

bool benchmark_variants_built() { return RADIALINIT_BENCHMARK_VARIANTS != 0; }

const std::vector<std::string>& benchmark_variant_suffixes() {
  static const std::vector<std::string> suffixes{"_std",       "_seed",     "_tuned",   "_small",
                                                 "_unpolished", "_unscaled", "_chart33", "_chart32",
                                                 "_box"};
  return suffixes;
}

bool is_benchmark_variant(const std::string& name) {
  for (const std::string& s : benchmark_variant_suffixes())
    if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) return true;
  return false;
}

const SolverInfo& find_solver(const std::string& name) {
  for (const SolverInfo& s : solver_table())
    if (s.name == name) return s;
  std::string known;
  for (const SolverInfo& s : solver_table()) known += (known.empty() ? "" : ", ") + s.name;
  std::string hint;
  if (is_benchmark_variant(name) && !benchmark_variants_built())
    hint = "; benchmark variants are built only with the CMake option RADIALINIT_BENCHMARK_VARIANTS=ON";
  throw std::invalid_argument("unknown solver '" + name + "' (known: " + known + ")" + hint);
}

}  // namespace radialinit
