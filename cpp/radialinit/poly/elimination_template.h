// The generic elimination-template solver (seed §3; Byröd, Josephson, Åström,
// ICCV 2007 for the basis selection). A problem supplies its equations as
// Polynomials and a generated template header (cpp/radialinit/templates/,
// written by scripts/gen_templates.py) describing an EliminationTemplate.
//
// solve(): fill the template C (rows = equation × multiplier, columns
// ordered E | R | P, the E columns sparsest first); one LU on the E and R
// columns (seed eq 5): a sparse phase (threshold partial pivoting, rows found
// through per-column lists, sparse row updates) until the active submatrix is
// half full, then a blocked dense LU with partial pivoting;
// X_R = -U_R2^{-1} C_R2 X_P (eq 8); with basis selection, an elimination of
// the P-only rows with complete pivoting picks the basis among P (the columns
// it does not pivot on) and expresses the other P monomials in it; the action
// matrix of the action variable x_a; its eigenvectors (real_eigenpairs.h:
// eigenvalues by QR iteration, vectors by inverse iteration, only for the
// real ones, all in one batch) are the basis monomials at the solutions.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "radialinit/poly/polynomial.h"
#include "radialinit/poly/real_eigenpairs.h"

namespace radialinit {

// Plain data, as generated (see scripts/templategen/emit.py).
struct EliminationTemplate {
  const char* name;
  int nvars, num_equations, rows, cols, num_e, num_r, num_p, dim, action_variable;
  int action_power;      // 1: the action matrix of x_a; -1: of 1/x_a
  bool basis_selection;  // false: P is a fixed basis (P = B)
  int unit_position;     // position of the monomial 1 (x_a for the action 1/x_a) within P
  const int* support_sizes;      // [num_equations]
  const int* support_exponents;  // [sum support_sizes][nvars], per equation
  const int* row_equation;       // [rows]
  const int* row_multiplier;     // [rows][nvars]
  const int* row_columns;        // per row, one column per term of its equation (-1: dropped)
  const int* column_exponents;   // [cols][nvars]
  const int* action_target;      // [num_p] column of x_a * P_j (P_j / x_a)
  const int* variable_position;  // [nvars] position of x_v (x_a x_v) within P
};

namespace poly {

class TemplateSolver {
 public:
  // `space` must contain every monomial of every equation support.
  TemplateSolver(const EliminationTemplate& t, const MonomialSpace& space);

  const EliminationTemplate& spec() const { return t_; }

  // Appends the real solutions (each a vector of nvars values) and returns their
  // number; 0 when the instance is degenerate (a zero pivot or a singular
  // block). Never throws on finite input.
  int solve(const std::vector<Polynomial>& equations, std::vector<Eigen::VectorXd>* solutions) const;

  // The two halves of solve(), for a problem that recovers the other unknowns
  // from the action variable's value more cheaply than from an eigenvector.
  struct Roots {
    Eigen::MatrixXd M;      // the action matrix
    RealEigenpairs eigen;   // of M
    Eigen::MatrixXd S;      // X_P = S X_B
    std::vector<double> values;  // x_a at its real eigenvalues (one of a near-real pair)
  };
  // False when the instance is degenerate.
  bool roots(const std::vector<Polynomial>& equations, Roots* roots) const;
  // The unknowns where x_a = `value` (one of roots.values), from the
  // eigenvector; false when that is not a finite affine solution.
  bool solution_at(const Roots& roots, double value, Eigen::VectorXd* x) const;

  // The action matrix and the map S (P monomials in basis coordinates: X_P =
  // S X_B) for one instance; false when degenerate. Exposed for tests.
  bool action_matrix(const std::vector<Polynomial>& equations, Eigen::MatrixXd* M,
                     Eigen::MatrixXd* S) const;

 private:
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  void fill(const std::vector<Polynomial>& equations, RowMatrix* C) const;

  // M's eigenvalue at the root x_a = `value` (x_a, or 1 / x_a for the action 1/x_a).
  double eigenvalue_at(double value) const { return t_.action_power == 1 ? value : 1.0 / value; }

  // The unknowns from v, an eigenvector of M at the root x_a = `value`.
  bool solution_from(const Roots& roots, const Eigen::Ref<const Eigen::VectorXd>& v, double value,
                     Eigen::VectorXd* x) const;

  const EliminationTemplate& t_;
  std::vector<int> term_index_;   // per equation term: index in the MonomialSpace
  std::vector<int> term_offset_;  // per equation: first term
};

}  // namespace poly
}  // namespace radialinit
