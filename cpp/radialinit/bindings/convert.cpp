#include "radialinit/bindings/convert.h"

#include <cmath>
#include <stdexcept>

namespace radialinit {

Points2 points_from_array(const DoubleArray& a, const std::string& name) {
  if (a.ndim() != 2 || a.shape(1) != 2) {
    std::string shape;
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    throw std::invalid_argument(name + " must be an (N, 2) array of points, got shape (" + shape + ")");
  }
  const auto r = a.unchecked<2>();
  Points2 pts(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    if (!std::isfinite(r(i, 0)) || !std::isfinite(r(i, 1)))
      throw std::invalid_argument(name + " contains a non-finite value (NaN or inf) in row " +
                                  std::to_string(i));
    pts[static_cast<std::size_t>(i)] = Point2(r(i, 0), r(i, 1));
  }
  return pts;
}

void check_point_count(std::size_t n1, std::size_t n2, int required, bool least_squares,
                       const std::string& name1, const std::string& name2) {
  if (n1 != n2)
    throw std::invalid_argument(name1 + " and " + name2 + " must have the same number of points, got " +
                                std::to_string(n1) + " and " + std::to_string(n2));
  const std::size_t req = static_cast<std::size_t>(required);
  if (least_squares ? n1 < req : n1 != req)
    throw std::invalid_argument(name1 + " must have " + (least_squares ? "at least " : "exactly ") +
                                std::to_string(required) + " points, got " + std::to_string(n1));
}

py::array_t<double> matrix_to_array(const Eigen::Matrix3d& M) {
  py::array_t<double> out({3, 3});
  auto w = out.mutable_unchecked<2>();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) w(r, c) = M(r, c);
  return out;
}

}  // namespace radialinit
