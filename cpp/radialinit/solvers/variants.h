// The benchmark-only solver variants, compiled only with the CMake option
// -DRADIALINIT_BENCHMARK_VARIANTS=ON (then also listed in solver_table()); each is
// defined beside its solver in solvers/<solver>.cpp. Kept out of solvers.h so that
// switching the option recompiles only the files that define or list them.
#pragma once

#include "radialinit/config.h"
#include "radialinit/types.h"

namespace radialinit {

#if RADIALINIT_BENCHMARK_VARIANTS
// _unscaled (the F solvers): without the per-instance rescaling of the
// coordinates (coordinate_scale.h).
// f_l1l2_9pt variants: _small: reduced template; _std: reduced, fixed basis;
// _seed: the seed's template (§4.1.3, 383 x 352), the chart F33 = 1 alone.
int f_l1l2_9pt_unscaled(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l1l2_9pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l1l2_9pt_small(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l1l2_9pt_seed(const Points2& x1, const Points2& x2, RadialSolutions* out);
// f_l1l2_9pt_chart33: always the chart F33 = 1 (the solver before its second
// chart); _small_chart32: the chart F32 = 1 on the reduced f_l1l2_9pt_f32_small template;
// _stable_chart32: F32 = 1 always on its 485 x 461 (no support box first: session 14's solver).
int f_l1l2_9pt_chart33(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l1l2_9pt_stable_chart32(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l1l2_9pt_small_chart32(const Points2& x1, const Points2& x2, RadialSolutions* out);

// e_l_6pt variants: _unpolished: without the final Gauss-Newton steps; _std: fixed
// basis; _tuned, _seed: the seed's templates (4.2.2); _chart33, _chart32: always the
// chart E33 = 1 (the solver before issue 13), always E32 = 1 (E31 = 1 when larger).
int e_l_6pt_unpolished(const Points2& x1, const Points2& x2, RadialSolutions* out);
int e_l_6pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out);
int e_l_6pt_tuned(const Points2& x1, const Points2& x2, RadialSolutions* out);
int e_l_6pt_seed(const Points2& x1, const Points2& x2, RadialSolutions* out);
int e_l_6pt_chart33(const Points2& x1, const Points2& x2, RadialSolutions* out);
int e_l_6pt_chart32(const Points2& x1, const Points2& x2, RadialSolutions* out);
int e_l_6pt_small_chart32(const Points2& x1, const Points2& x2, RadialSolutions* out);
int e_l_6pt_both_chart32(const Points2& x1, const Points2& x2, RadialSolutions* out);
// _box: E33 = 1 and E32 = 1 beside it on the 39 x 95 templates inside the
// system's support (action 1/λ); _box_chart33: E33 = 1 alone on it.
int e_l_6pt_box(const Points2& x1, const Points2& x2, RadialSolutions* out);
int e_l_6pt_box_chart33(const Points2& x1, const Points2& x2, RadialSolutions* out);

// f_l_8pt variants: _unpolished: without the final Gauss-Newton steps; _std: fixed basis;
// _chart33, _chart32: always the chart F33 = 1 (the solver before issue 13), always F32 = 1.
int f_l_8pt_unscaled(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l_8pt_unpolished(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l_8pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l_8pt_chart33(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l_8pt_chart32(const Points2& x1, const Points2& x2, RadialSolutions* out);
// _box: both charts on the 19 x 39 templates inside their support (action 1/λ).
int f_l_8pt_box(const Points2& x1, const Points2& x2, RadialSolutions* out);
#endif

}  // namespace radialinit
