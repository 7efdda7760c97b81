// Declarations of every solver; each is defined in its own file solvers/<name>.cpp.
// Contract (PoseLib style): append every real, finite solution to *out (which is
// cleared first) and return their number. Inputs are validated by the caller.
// The benchmark-only variants are declared in solvers/variants.h.
#pragma once

#include "radialinit/types.h"

namespace radialinit {

int f_l1l2_16pt(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l1l2_12pt(const Points2& x1, const Points2& x2, RadialSolutions* out);
int f_l_9pt(const Points2& x1, const Points2& x2, RadialSolutions* out);

// f_l1l2_9pt: the seed's template.
int f_l1l2_9pt(const Points2& x1, const Points2& x2, RadialSolutions* out);

// e_l_6pt: the default template.
int e_l_6pt(const Points2& x1, const Points2& x2, RadialSolutions* out);

// f_l_8pt: the default template.
int f_l_8pt(const Points2& x1, const Points2& x2, RadialSolutions* out);

}  // namespace radialinit
