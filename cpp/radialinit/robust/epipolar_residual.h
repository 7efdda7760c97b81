// First-order (Sampson) distance of a correspondence to a radial-distortion
// epipolar model, in DISTORTED pixels of both images.
//
// The constraint c(x1, x2) = u2^T M u1 with u_i = (x_i, y_i, 1 + lambda_i r_i^2)
// (CONVENTIONS.md) is linearised in the four distorted coordinates through the
// division model's Jacobian du/dx = (1, 0, 2 lambda x), du/dy = (0, 1, 2 lambda y);
// coordinates are in solver units (normalized or calibrated) and `scale_i` is the
// number of pixels per unit, so the distance is c / |grad_px c|.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "radialinit/types.h"

namespace radialinit {

struct EpipolarModel {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();  // F (normalized) or E (calibrated)
  double lambda1 = 0.0;
  double lambda2 = 0.0;
};

struct PixelScales {
  double inv_sq1 = 1.0;  // 1 / scale1^2
  double inv_sq2 = 1.0;
  PixelScales() = default;
  PixelScales(double scale1, double scale2)
      : inv_sq1(1.0 / (scale1 * scale1)), inv_sq2(1.0 / (scale2 * scale2)) {}
};

// Squared Sampson distance in pixels^2; +inf where the gradient vanishes.
inline double sampson_sq(const EpipolarModel& m, const Point2& x1, const Point2& x2,
                         const PixelScales& s) {
  const Eigen::Vector3d u1 = lift(x1, m.lambda1), u2 = lift(x2, m.lambda2);
  const Eigen::Vector3d g1 = m.M.transpose() * u2, g2 = m.M * u1;
  const double c = u2.dot(g2);
  const double a1 = g1(0) + 2.0 * m.lambda1 * x1(0) * g1(2);
  const double b1 = g1(1) + 2.0 * m.lambda1 * x1(1) * g1(2);
  const double a2 = g2(0) + 2.0 * m.lambda2 * x2(0) * g2(2);
  const double b2 = g2(1) + 2.0 * m.lambda2 * x2(1) * g2(2);
  const double n2 = (a1 * a1 + b1 * b1) * s.inv_sq1 + (a2 * a2 + b2 * b2) * s.inv_sq2;
  return n2 > 0.0 ? c * c / n2 : std::numeric_limits<double>::infinity();
}

// Signed Sampson residual r (pixels) with its derivatives with respect to the nine
// entries of M (row-major) and to lambda1, lambda2. Returns false where undefined.
struct ResidualJacobian {
  double r = 0.0;
  Eigen::Matrix<double, 9, 1> dM;
  double dl1 = 0.0, dl2 = 0.0;
};
bool sampson_residual_jacobian(const EpipolarModel& m, const Point2& x1, const Point2& x2,
                               const PixelScales& s, ResidualJacobian* out);

}  // namespace radialinit
