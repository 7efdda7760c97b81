#include "radialinit/poly/elimination_template.h"

#include <algorithm>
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

// Rows whose pivot candidate is at least this fraction of the column's largest
// entry compete on sparsity (threshold partial pivoting, as sparse LU codes do):
// it bounds element growth while keeping the fill-in of the sparse template low.
constexpr double kPivotThreshold = 0.1;

// In-place LU of the row-major C on its first k columns (applied across all
// columns), threshold partial pivoting, sparse row updates. False on an exactly
// zero pivot column. nz, count: scratch.
template <class Matrix>
bool eliminate_columns(Matrix* C, int k, std::vector<int>* nz, std::vector<int>* count) {
  Matrix& A = *C;
  const int rows = static_cast<int>(A.rows()), cols = static_cast<int>(A.cols());
  count->resize(rows);
  for (int i = 0; i < rows; ++i) (*count)[i] = static_cast<int>((A.row(i).array() != 0.0).count());
  for (int j = 0; j < k; ++j) {
    double best = 0.0;
    for (int i = j; i < rows; ++i) best = std::max(best, std::abs(A(i, j)));
    if (!(best > 0.0) || !std::isfinite(best)) return false;
    int p = -1;
    for (int i = j; i < rows; ++i)
      if (std::abs(A(i, j)) >= kPivotThreshold * best && (p < 0 || (*count)[i] < (*count)[p])) p = i;
    if (p != j) {
      A.row(p).swap(A.row(j));
      std::swap((*count)[p], (*count)[j]);
    }
    const double inv = 1.0 / A(j, j);
    const int n = cols - j - 1;
    nz->clear();
    for (int c = j + 1; c < cols; ++c)
      if (A(j, c) != 0.0) nz->push_back(c);
    const bool sparse = 2 * static_cast<int>(nz->size()) < n;
    for (int i = j + 1; i < rows; ++i) {
      const double l = A(i, j);
      if (l == 0.0) continue;
      const double f = l * inv;
      A(i, j) = 0.0;
      if (sparse) {
        int& ci = (*count)[i];
        --ci;
        for (const int c : *nz) {
          const double before = A(i, c);
          A(i, c) = before - f * A(j, c);
          ci += before == 0.0;
        }
      } else {
        A.row(i).tail(n).noalias() -= f * A.row(j).tail(n);
        (*count)[i] = static_cast<int>((A.row(i).tail(n).array() != 0.0).count());
      }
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
  std::vector<int> nz, count;
  if (!eliminate_columns(&C, k, &nz, &count)) return false;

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
    // Real, or a near-real pair (round-off can split a double real root):
    // keep the real part of one of the pair.
    if (std::abs(ev.imag()) > 1e-8 * std::max(1.0, std::abs(ev.real()))) continue;
    if (ev.imag() < 0.0) continue;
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
