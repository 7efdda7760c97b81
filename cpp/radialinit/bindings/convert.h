// Conversion and validation at the Python boundary. Every check raises
// std::invalid_argument, which pybind11 turns into ValueError.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "radialinit/types.h"

namespace radialinit {

namespace py = pybind11;
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// (N, 2) finite float64 array -> Points2; throws naming `name` on bad shape or values.
Points2 points_from_array(const DoubleArray& a, const std::string& name);

// Raises unless the two point sets have the same count and that count fits the solver.
void check_point_count(std::size_t n1, std::size_t n2, int required, bool least_squares,
                       const std::string& name1 = "x1", const std::string& name2 = "x2");

py::array_t<double> matrix_to_array(const Eigen::Matrix3d& M);

}  // namespace radialinit
