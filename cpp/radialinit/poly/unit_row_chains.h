// Eigenvectors of an action matrix from its unit rows. Most rows of a Gröbner
// solver's action matrix M are unit vectors: x_a times a basis monomial is
// another basis monomial, row i = e_j. At an eigenpair M v = μ v such a row
// says v_j = μ v_i, so v_i = v_h / μ^L, where the chain i -> j -> ... reaches
// a row h that is not a unit row (a "dense" row) after L steps. The dense
// rows then give the square system P(μ) w = 0 on w = v restricted to them,
//   P_ab = Σ_{j: head(j) = b} M_{d_a j} μ^{-L(j)} − μ δ_ab,
// a d × d null vector in place of an n × n one (e_l_6pt's box: d = 20 of
// n = 56). Its null vector comes from inverse iteration on a partial-pivot LU.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace radialinit::poly {

class UnitRowChains {
 public:
  // The chains of M's unit rows (exactly one entry, equal to 1). False, and
  // nothing to use, when a chain closes on itself or is kMaxLength steps or
  // longer, or when M's dense rows are more than kMaxDenseShare of its rows
  // (the reduction would gain little).
  bool build(const Eigen::MatrixXd& M);

  // A unit-norm eigenvector of M at its eigenvalue μ; false (use another
  // method) when μ is too small to divide by or the result is not finite.
  bool eigenvector(double mu, Eigen::VectorXd* v) const;

  static constexpr double kMaxDenseShare = 0.6;
  static constexpr int kMaxLength = 64;
  // The largest |M v − μ v| / (|M|_F |v|) eigenvector() returns: LAPACK's
  // eigenvectors reach 2e-15 on tests/test_unit_row_chains.py's matrices.
  static constexpr double kMaxResidual = 1e-13;

 private:
  std::vector<int> dense_;   // the dense rows of M
  std::vector<int> head_;    // per row of M: the position in dense_ of its chain's end
  std::vector<int> length_;  // per row of M: the chain's steps to that end
  int max_length_ = 0;
  double scale_ = 0.0;      // the largest |M_ij|
  double frobenius_ = 0.0;  // |M|_F
  std::vector<int> group_start_;     // per chain end: its first column in grouped_
  Eigen::MatrixXd grouped_;          // M's dense rows, columns grouped by chain end
  std::vector<int> grouped_length_;  // per column of grouped_: its chain's length
  std::vector<int> next_, position_, order_;  // build()'s scratch
  mutable Eigen::MatrixXd P_, P0_;  // eigenvector()'s scratch: P(μ) and its LU
  mutable Eigen::VectorXd w_;
  mutable std::vector<int> pivot_;
};

}  // namespace radialinit::poly
