// A seeded synthetic two-view instance for the C++ example and tests: the seed
// paper's protocol (Kukelova et al. 2010, §6.1; the same geometry as
// radialinit.synthetic.make_two_view in Python, another random stream).
//
// 3-D points uniform in a cube of side 2 at distance 1.5, 6-20° off camera 1's
// axis; camera 2 displaced by 0.6 in a random direction, looking at a random
// point of the cube's central half with a random roll. Focal length = the
// normalization scale s = max(w, h) / 2, so normalized and calibrated
// coordinates coincide (the E solver takes the same points). Each image has its
// own division distortion λ (normalized units); `inlier_ratio` of the
// correspondences are true matches, the others uniform random pixels; Gaussian
// noise of `noise_px` on every pixel.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "radialinit/types.h"

namespace radialinit_example {

using radialinit::Point2;
using radialinit::Points2;

struct TwoViewInstance {
  int width = 1000, height = 1000;
  double scale = 500.0;                    // s: pixels per normalized unit (and the focal length)
  Eigen::Vector2d center{500.0, 500.0};    // distortion centre = principal point (pixels)
  double lambda1 = 0.0, lambda2 = 0.0;     // normalized units
  Eigen::Matrix3d F;                       // u2^T F u1 = 0 on normalized points, unit norm
  Points2 x1_px, x2_px;                    // pixels
  Points2 x1, x2;                          // normalized: (x_px - center) / scale
  std::vector<char> inlier;                // true matches
};

inline Eigen::Matrix3d rotation(Eigen::Vector3d axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// Inverse of undistortion x_u = x_d / (1 + λ r_d²); false where no real root exists.
inline bool distort(const Eigen::Vector2d& xu, double lambda, Eigen::Vector2d* xd) {
  const double disc = 1.0 - 4.0 * lambda * xu.squaredNorm();
  if (!(disc >= 0.0)) return false;
  *xd = xu * (2.0 / (1.0 + std::sqrt(disc)));
  return true;
}

inline TwoViewInstance make_two_view(int num_points, double inlier_ratio, double lambda1, double lambda2,
                                     double noise_px, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  const double cube_side = 2.0, cube_distance = 1.5, baseline = 0.6;

  TwoViewInstance p;
  p.lambda1 = lambda1;
  p.lambda2 = lambda2;
  const Eigen::Vector2d half(p.width / (2.0 * p.scale), p.height / (2.0 * p.scale));

  // Neither camera fixates the cube centre (F33 != 0: the F33 = 1 chart of the
  // Groebner solvers holds the true solution).
  const Eigen::Vector3d tilt_axis(normal(rng), normal(rng), 0.0);
  const Eigen::Vector3d cube_center = rotation(tilt_axis, uniform(0.1, 0.35)) * Eigen::Vector3d(0, 0, cube_distance);
  Eigen::Vector3d direction(normal(rng), normal(rng), 0.3 * normal(rng));
  const Eigen::Vector3d C2 = baseline * direction.normalized();
  const Eigen::Vector3d target =
      cube_center + 0.5 * cube_side * Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
  // Look-at rotation (cam_from_world) of camera 2, then a roll about its axis.
  const Eigen::Vector3d z = (target - C2).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d(0, -1, 0).cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.row(0) = x;
  R.row(1) = y;
  R.row(2) = z;
  R = rotation(Eigen::Vector3d::UnitZ(), uniform(-0.2, 0.2)) * R;
  const Eigen::Vector3d t = -R * C2;
  Eigen::Matrix3d tx;
  tx << 0, -t(2), t(1), t(2), 0, -t(0), -t(1), t(0), 0;
  p.F = (tx * R).normalized();

  const int n_true = static_cast<int>(std::lround(inlier_ratio * num_points));
  Points2 a, b;
  for (int tries = 0; static_cast<int>(a.size()) < n_true; ++tries) {
    if (tries > 1000000) throw std::runtime_error("make_two_view: the cube is not visible in both cameras");
    const Eigen::Vector3d P =
        cube_center + cube_side * Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
    const Eigen::Vector3d Q = R * P + t;
    if (P(2) < 1e-9 || Q(2) < 1e-9) continue;
    Eigen::Vector2d d1, d2;
    if (!distort(P.head<2>() / P(2), lambda1, &d1) || !distort(Q.head<2>() / Q(2), lambda2, &d2)) continue;
    if ((d1.cwiseAbs().array() >= half.array()).any() || (d2.cwiseAbs().array() >= half.array()).any()) continue;
    a.push_back(d1 * p.scale + p.center);
    b.push_back(d2 * p.scale + p.center);
  }
  std::vector<char> is_true(a.size(), 1);
  for (int i = n_true; i < num_points; ++i) {
    a.emplace_back(unit(rng) * p.width, unit(rng) * p.height);
    b.emplace_back(unit(rng) * p.width, unit(rng) * p.height);
    is_true.push_back(0);
  }
  std::vector<int> order(num_points);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  for (int i : order) {
    Point2 u = a[i], v = b[i];
    if (noise_px > 0) {
      u += noise_px * Eigen::Vector2d(normal(rng), normal(rng));
      v += noise_px * Eigen::Vector2d(normal(rng), normal(rng));
    }
    p.x1_px.push_back(u);
    p.x2_px.push_back(v);
    p.x1.push_back((u - p.center) / p.scale);
    p.x2.push_back((v - p.center) / p.scale);
    p.inlier.push_back(is_true[i]);
  }
  return p;
}

}  // namespace radialinit_example
