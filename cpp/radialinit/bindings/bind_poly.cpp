// Bindings of the numerical kernels under poly/ that tests check directly.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <stdexcept>

#include "radialinit/poly/real_eigenpairs.h"

namespace py = pybind11;

namespace radialinit {

void bind_poly(py::module_& m) {
  m.def(
      "real_eigenpairs",
      [](const Eigen::MatrixXd& M, bool batched) {
        if (M.rows() != M.cols() || M.rows() == 0)
          throw py::value_error("real_eigenpairs: M must be a non-empty square matrix");
        if (!M.allFinite()) throw py::value_error("real_eigenpairs: M must be finite");
        poly::RealEigenpairs eig;
        if (!eig.compute(M)) throw std::runtime_error("real_eigenpairs: the QR iteration did not converge");
        const Eigen::VectorXcd& w = eig.eigenvalues();
        std::vector<double> real;
        for (Eigen::Index i = 0; i < w.size(); ++i)
          if (w(i).imag() == 0.0) real.push_back(w(i).real());
        Eigen::MatrixXd V(M.rows(), static_cast<Eigen::Index>(real.size()));
        if (batched)
          eig.eigenvectors(real.data(), static_cast<int>(real.size()), &V);
        else
          for (size_t j = 0; j < real.size(); ++j) V.col(static_cast<Eigen::Index>(j)) = eig.eigenvector(real[j]);
        return py::make_tuple(Eigen::VectorXcd(w), Eigen::Map<Eigen::VectorXd>(real.data(), real.size()).eval(), V);
      },
      py::arg("M"), py::arg("batched") = true,
      "Eigenvalues of M (Hessenberg + Francis double-shift QR, no Schur vectors) and a unit "
      "eigenvector per real eigenvalue (inverse iteration, all in one batch or, batched=False, one "
      "at a time): (eigenvalues, real_eigenvalues, vectors).");
}

}  // namespace radialinit
