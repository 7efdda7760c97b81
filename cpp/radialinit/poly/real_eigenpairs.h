// Eigenvalues of a small dense matrix and eigenvectors of its real ones, for
// the action matrices of the Gröbner solvers, which need a vector only for the
// real eigenvalues. Reduction to Hessenberg form by stabilised elementary
// similarity transformations (half the arithmetic of Householder reflectors,
// which take over where the elimination grows the entries), the Francis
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
  // inverse iteration with the Hessenberg matrix H = Y M Y⁻¹, O(n²).
  Eigen::VectorXd eigenvector(double mu) const;

  // The eigenvectors of the real eigenvalues mus[0 .. count), as the columns
  // of *V (each as eigenvector() gives it), computed eight at a time.
  void eigenvectors(const double* mus, int count, Eigen::MatrixXd* V) const;

  // For the inverse iteration (real_eigenpairs.cpp).
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using Pack = double __attribute__((vector_size(16)));
  // How H came from M: H on and above the subdiagonal of `packed`, the
  // transformations below it; Householder's with their coefficients `tau`,
  // else (tau empty) the elimination's multipliers with its swaps `pivots`.
  struct Reduction {
    Eigen::MatrixXd packed;
    Eigen::VectorXd tau;
    std::vector<int> pivots;
  };

 private:
  Reduction reduction_;
  Eigen::HessenbergDecomposition<Eigen::MatrixXd> householder_;  // the fallback's workspace
  RowMatrix H_;  // the Hessenberg matrix, row-major (its rows enter the LU)
  mutable std::vector<Pack> scratch_;
  Eigen::VectorXcd values_;
  double scale_ = 0.0;  // Frobenius norm of H
};

}  // namespace radialinit::poly
