// Epipolar matrix with the lambdas known: the linear 8-point algorithm on lifted
// points u_i = (x, y, 1 + lambda r^2), projected on the rank-2 (F) or essential
// (E, singular values 1, 1, 0) manifold. Used by kernel voting once lambda is voted.
#pragma once

#include <vector>

#include "radialinit/robust/epipolar_residual.h"

namespace radialinit {

// Least squares over the correspondences `subset` (at least 8). Returns false when
// the system is degenerate.
bool fixed_lambda_linear(const Points2& x1, const Points2& x2, const std::vector<int>& subset,
                         double lambda1, double lambda2, bool essential, EpipolarModel* out);

}  // namespace radialinit
