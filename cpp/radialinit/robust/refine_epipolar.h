// Non-linear refinement of a radial-distortion epipolar model on a set of
// correspondences: Levenberg-Marquardt on the Sampson distance in distorted pixels
// (epipolar_residual.h) with a Cauchy loss.
//
// F is kept on the rank-2 manifold as U diag(cos phi, sin phi, 0) V^T (U, V
// rotations updated by exp of so(3) increments: 7 dof); E on the essential
// manifold as U diag(1, 1, 0) V^T / sqrt(2) (5 dof, the common rotation of U and V
// about z is a gauge direction the damping takes care of). The lambdas are free,
// shared (lambda1 == lambda2) or fixed.
#pragma once

#include <vector>

#include "radialinit/robust/epipolar_residual.h"

namespace radialinit {

enum class LambdaMode { kFixed, kShared, kIndependent };

struct RefineOptions {
  int max_iterations = 30;
  double loss_scale_px = 1.0;  // Cauchy scale: rho(r^2) = c^2 log(1 + r^2 / c^2)
  bool essential = false;
  LambdaMode lambda_mode = LambdaMode::kIndependent;
};

// Refines *m on the correspondences `subset`; returns the final robust cost
// (or +inf, leaving *m untouched, if the model is degenerate).
double refine_epipolar(const Points2& x1, const Points2& x2, const std::vector<int>& subset,
                       const PixelScales& scales, const RefineOptions& opt, EpipolarModel* m);

}  // namespace radialinit
