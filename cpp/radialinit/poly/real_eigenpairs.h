// Eigenvalues of a small dense matrix and eigenvectors of its real ones, for
// the action matrices of the Gröbner solvers, which need a vector only for the
// real eigenvalues. Householder reduction to Hessenberg form, the Francis
// double-shift QR iteration restricted to the active window (eigenvalues only,
// no Schur vectors: Golub & Van Loan, Matrix Computations, Alg. 7.5.1-7.5.2),
// then inverse iteration on the Hessenberg matrix for each requested real
// eigenvalue, transformed back. Eigen::EigenSolver accumulates the Schur
// vectors for every eigenvalue, which costs about twice as much.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace radialinit::poly {

class RealEigenpairs {
 public:
  // False when M is not finite or the QR iteration does not converge.
  bool compute(const Eigen::MatrixXd& M);

  // All n eigenvalues (complex pairs adjacent, in no particular order).
  const Eigen::VectorXcd& eigenvalues() const { return values_; }

  // An eigenvector of the real eigenvalue `mu` (unit 2-norm): two steps of
  // inverse iteration with the Hessenberg matrix H = Qᵀ M Q, O(n²).
  Eigen::VectorXd eigenvector(double mu) const;

 private:
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::HessenbergDecomposition<Eigen::MatrixXd> hessenberg_;
  // The Hessenberg matrix, kept for the inverse iteration, and that
  // iteration's scratch: row-major, so that its row operations and
  // back-substitution run along contiguous memory.
  RowMatrix H_;
  mutable RowMatrix lu_;
  mutable Eigen::VectorXd rhs_;  // a step's right-hand side, kept for the overflow fallback
  mutable std::vector<char> swapped_;
  Eigen::VectorXcd values_;
  double scale_ = 0.0;  // Frobenius norm of H
};

}  // namespace radialinit::poly
