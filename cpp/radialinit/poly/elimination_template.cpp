#include "radialinit/poly/elimination_template.h"

#include <cmath>
#include <complex>
#include <stdexcept>

namespace radialinit::poly {

TemplateSolver::TemplateSolver(const EliminationTemplate& t, const MonomialSpace& space) : t_(t) {
  if (space.nvars() != t.nvars) throw std::invalid_argument("TemplateSolver: variable count mismatch");
  int offset = 0;
  for (int e = 0; e < t.num_equations; ++e) {
    term_offset_.push_back(offset);
    for (int k = 0; k < t.support_sizes[e]; ++k, ++offset)
      term_index_.push_back(space.index(t.support_exponents + static_cast<size_t>(offset) * t.nvars));
  }
  term_offset_.push_back(offset);
}

void TemplateSolver::fill(const std::vector<Polynomial>& eqs, RowMatrix* C) const {
  C->setZero(t_.rows, t_.cols);
  const int* col = t_.row_columns;
  for (int r = 0; r < t_.rows; ++r) {
    const int e = t_.row_equation[r];
    const Polynomial& f = eqs[e];
    for (int k = term_offset_[e]; k < term_offset_[e + 1]; ++k, ++col)
      if (*col >= 0) (*C)(r, *col) = f[term_index_[k]];
  }
}

namespace {

// In-place LU with partial pivoting on the first k columns of the row-major C,
// applied across all columns; zero multipliers skip their row (the template is
// sparse). False on an exactly zero pivot column.
template <class Matrix>
bool eliminate_columns(Matrix* C, int k) {
  Matrix& A = *C;
  const int rows = static_cast<int>(A.rows()), cols = static_cast<int>(A.cols());
  for (int j = 0; j < k; ++j) {
    int p = j;
    double best = std::abs(A(j, j));
    for (int i = j + 1; i < rows; ++i) {
      const double a = std::abs(A(i, j));
      if (a > best) {
        best = a;
        p = i;
      }
    }
    if (!(best > 0.0) || !std::isfinite(best)) return false;
    if (p != j) A.row(p).swap(A.row(j));
    const double inv = 1.0 / A(j, j);
    const int n = cols - j - 1;
    for (int i = j + 1; i < rows; ++i) {
      const double l = A(i, j);
      if (l == 0.0) continue;
      A.row(i).tail(n).noalias() -= (l * inv) * A.row(j).tail(n);
      A(i, j) = 0.0;
    }
  }
  return true;
}

}  // namespace

bool TemplateSolver::action_matrix(const std::vector<Polynomial>& eqs, Eigen::MatrixXd* M,
                                   Eigen::MatrixXd* S) const {
  if (static_cast<int>(eqs.size()) != t_.num_equations)
    throw std::invalid_argument("TemplateSolver: wrong number of equations");
  RowMatrix C;
  fill(eqs, &C);
  const int ne = t_.num_e, nr = t_.num_r, np = t_.num_p, dim = t_.dim, k = ne + nr;
  if (!eliminate_columns(&C, k)) return false;

  // Eq 8: X_R = TR X_P.
  Eigen::MatrixXd TR = -C.block(ne, k, nr, np);
  C.block(ne, ne, nr, nr).triangularView<Eigen::Upper>().solveInPlace(TR);

  std::vector<int> basis(dim);
  if (t_.basis_selection) {
    // P-only rows: their column-pivoted QR sends the best conditioned P
    // monomials to the front (reducible), the last dim columns form the basis.
    const int r = np - dim;
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(C.block(k, k, t_.rows - k, np));
    const auto& perm = qr.colsPermutation().indices();
    const auto& QR = qr.matrixQR();
    if (!(std::abs(QR(r - 1, r - 1)) > 0.0)) return false;
    Eigen::MatrixXd red = -QR.block(0, r, r, dim);
    QR.topLeftCorner(r, r).triangularView<Eigen::Upper>().solveInPlace(red);
    S->setZero(np, dim);
    for (int i = 0; i < dim; ++i) {
      basis[i] = perm(r + i);
      (*S)(basis[i], i) = 1.0;
    }
    for (int j = 0; j < r; ++j) S->row(perm(j)) = red.row(j);
  } else {
    *S = Eigen::MatrixXd::Identity(np, dim);
    for (int i = 0; i < dim; ++i) basis[i] = i;
  }

  M->resize(dim, dim);
  for (int i = 0; i < dim; ++i) {
    const int target = t_.action_target[basis[i]];
    if (target >= k)
      M->row(i) = S->row(target - k);
    else
      M->row(i) = TR.row(target - ne) * (*S);
  }
  return M->allFinite() && S->allFinite();
}

int TemplateSolver::solve(const std::vector<Polynomial>& eqs,
                          std::vector<Eigen::VectorXd>* solutions) const {
  Eigen::MatrixXd M, S;
  if (!action_matrix(eqs, &M, &S)) return 0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(M, true);
  if (es.info() != Eigen::Success) return 0;
  const auto& values = es.eigenvalues();
  const auto& vectors = es.eigenvectors();
  int found = 0;
  for (int i = 0; i < t_.dim; ++i) {
    const std::complex<double> ev = values(i);
    if (std::abs(ev.imag()) > 1e-10 * std::max(1.0, std::abs(ev.real()))) continue;
    if (ev.imag() < 0.0 && ev.imag() != 0.0) continue;  // one of a near-real pair
    Eigen::VectorXcd v = vectors.col(i);
    Eigen::Index big;
    v.cwiseAbs().maxCoeff(&big);
    const Eigen::VectorXd xb = (v / v(big)).real();
    const Eigen::VectorXd xp = S * xb;
    const double one = xp(t_.unit_position);
    if (!(std::abs(one) > 1e-12 * xp.cwiseAbs().maxCoeff())) continue;
    Eigen::VectorXd x(t_.nvars);
    for (int var = 0; var < t_.nvars; ++var) x(var) = xp(t_.variable_position[var]) / one;
    x(t_.action_variable) = ev.real();
    if (!x.allFinite()) continue;
    solutions->push_back(x);
    ++found;
  }
  return found;
}

}  // namespace radialinit::poly
