// Declarations of every solver; each is defined in its own file solvers/<name>.cpp.
// Contract (PoseLib style): append every real, finite solution to *out (which is
// cleared first) and return their number. Inputs are validated by the caller.
#pragma once

#include "radialinit/types.h"

namespace radialinit {

int f_l1l2_16pt(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l1l2_12pt(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l_9pt(const Points2& x1, const Points2& x2, RadialSolutions* out);

// f_l1l2_9pt: the seed's template (default); _small: reduced; _std: reduced, fixed basis.
int f_l1l2_9pt(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l1l2_9pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l1l2_9pt_small(const Points2& x1, const Points2& x2, RadialSolutions* out);

// e_l_6pt: the default template; _unpolished: without the final Gauss-Newton steps;
// _std: fixed basis; _tuned, _seed: the seed's templates (4.2.2).
int e_l_6pt(const Points2& x1, const Points2& x2, RadialSolutions* out);
int e_l_6pt_unpolished(const Points2& x1, const Points2& x2, RadialSolutions* out);
int e_l_6pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out);
int e_l_6pt_tuned(const Points2& x1, const Points2& x2, RadialSolutions* out);
int e_l_6pt_seed(const Points2& x1, const Points2& x2, RadialSolutions* out);

// f_l_8pt: the default template; _unpolished: without the final Gauss-Newton steps;
// _std: fixed basis.
int f_l_8pt(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l_8pt_unpolished(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l_8pt_std(const Points2& x1, const Points2& x2, RadialSolutions* out);

}  // namespace radialinit
