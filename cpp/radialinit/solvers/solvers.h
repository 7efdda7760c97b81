// Declarations of every solver; each is defined in its own file solvers/<name>.cpp.
// Contract (PoseLib style): append every real, finite solution to *out (which is
// cleared first) and return their number. Inputs are validated by the caller.
#pragma once

#include "radialinit/types.h"

namespace radialinit {

}  // namespace radialinit
