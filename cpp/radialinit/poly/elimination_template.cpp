#include "radialinit/poly/elimination_template.h"

#include "radialinit/poly/phase_times.h"
#include "radialinit/poly/real_eigenpairs.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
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

// Scratch of the sparse elimination, reused across solves of one thread.
struct Elimination {
  std::vector<std::vector<int>> column_rows;  // per eliminated column: rows that may hold it
  std::vector<int> count;                     // nonzeros per row (an upper bound after dense updates)
  std::vector<int> pivot_row;                 // per eliminated column: its (physical) pivot row
  std::vector<char> used;                     // row already a pivot row
  std::vector<int> nz;
  Eigen::MatrixXd dense;
};

// Column lists and row counts of the freshly filled C (the template's pattern,
// exact zeros skipped), for the first k columns.
template <class Matrix>
void index_columns(const EliminationTemplate& t, const std::vector<int>& term_offset, const Matrix& C,
                   int k, Elimination* w) {
  w->column_rows.resize(k);
  for (auto& list : w->column_rows) list.clear();
  w->count.assign(t.rows, 0);
  w->used.assign(t.rows, 0);
  w->pivot_row.assign(k, -1);
  w->nz.resize(C.cols());
  const int* col = t.row_columns;
  for (int r = 0; r < t.rows; ++r) {
    const int e = t.row_equation[r];
    for (int term = term_offset[e]; term < term_offset[e + 1]; ++term, ++col)
      if (*col >= 0 && C(r, *col) != 0.0) {
        ++w->count[r];
        if (*col < k) w->column_rows[*col].push_back(r);
      }
  }
}

// The dense phase: columns j..k-1 of the rows not yet used, gathered into a
// column-major block, blocked LU with partial pivoting, written back to C
// (U rows in place, multipliers zeroed).
template <class Matrix>
bool eliminate_dense(Matrix* C, int j0, int k, Elimination* w) {
  const int rows = static_cast<int>(C->rows()), cols = static_cast<int>(C->cols());
  std::vector<int> active;
  for (int i = 0; i < rows; ++i)
    if (!w->used[i]) active.push_back(i);
  const int m = static_cast<int>(active.size()), width = cols - j0, steps = k - j0;
  Eigen::MatrixXd& D = w->dense;
  D.resize(m, width);
  for (int a = 0; a < m; ++a) D.row(a) = C->row(active[a]).tail(width);
  // Blocked right-looking LU (as LAPACK's getrf): factor a panel of columns,
  // solve for its U rows, update the trailing block with one matrix product.
  constexpr int kPanel = 16;
  for (int s0 = 0; s0 < steps; s0 += kPanel) {
    const int b = std::min(kPanel, steps - s0), end = s0 + b;
    for (int s = s0; s < end; ++s) {
      Eigen::Index q;
      const double best = D.col(s).tail(m - s).cwiseAbs().maxCoeff(&q);
      if (!(best > 0.0) || !std::isfinite(best)) return false;
      q += s;
      if (q != s) {
        D.row(q).swap(D.row(s));
        std::swap(active[q], active[s]);
      }
      const int below = m - s - 1;
      D.col(s).tail(below) /= D(s, s);
      D.block(s + 1, s + 1, below, end - s - 1).noalias() -=
          D.col(s).tail(below) * D.row(s).segment(s + 1, end - s - 1);
    }
    const int right = width - end, below = m - end;
    D.block(s0, s0, b, b).triangularView<Eigen::UnitLower>().solveInPlace(D.block(s0, end, b, right));
    D.block(end, end, below, right).noalias() -= D.block(end, s0, below, b) * D.block(s0, end, b, right);
  }
  D.leftCols(steps).triangularView<Eigen::StrictlyLower>().setZero();
  for (int a = 0; a < m; ++a) C->row(active[a]).tail(width) = D.row(a);
  for (int s = 0; s < steps; ++s) {
    w->pivot_row[j0 + s] = active[s];
    w->used[active[s]] = 1;
  }
  return true;
}

// LU of the row-major C on its first k columns (updates applied across all
// columns), rows left in place: pivot_row[j] is the row of the j-th pivot.
// Threshold partial pivoting; a row is visited only if it holds the column
// (column lists, extended on fill-in). Switches to
// eliminate_dense once the active rows are half full. False on a zero or non-finite pivot column.
template <class Matrix>
bool eliminate_columns(Matrix* C, int k, Elimination* w) {
  const int cols = static_cast<int>(C->cols());
  double* const a = C->data();  // row-major; raw pointers keep the inner loops in registers
  char* const used = w->used.data();
  int* const count = w->count.data();
  // Nonzeros and rows of the active submatrix: once it is half full, the rest is dense.
  long active_nnz = 0;
  int active_rows = static_cast<int>(C->rows());
  for (int i = 0; i < active_rows; ++i) active_nnz += count[i];
  for (int j = 0; j < k; ++j) {
    if (2 * active_nnz >= static_cast<long>(active_rows) * (cols - j)) return eliminate_dense(C, j, k, w);
    const std::vector<int>& candidates = w->column_rows[j];
    double best = 0.0;
    for (const int i : candidates)
      if (!used[i]) best = std::max(best, std::abs(a[i * cols + j]));
    if (!(best > 0.0) || !std::isfinite(best)) return false;
    int p = -1;
    for (const int i : candidates)
      if (!used[i] && std::abs(a[i * cols + j]) >= kPivotThreshold * best && (p < 0 || count[i] < count[p])) p = i;
    used[p] = 1;
    w->pivot_row[j] = p;
    const double* const pivot = a + p * cols;
    const double inv = 1.0 / pivot[j];
    // The pivot row's nonzero columns after j, gathered without branches; the
    // first num_er of them are eliminated columns (E | R).
    int* const nz_begin = w->nz.data();
    int num_nz = 0;
    const auto gather = [&](int from, int to) {
      for (int c = from; c < to; ++c) {
        nz_begin[num_nz] = c;
        num_nz += pivot[c] != 0.0;
      }
    };
    gather(j + 1, k);
    const int num_er = num_nz;
    gather(k, cols);
    active_nnz -= count[p];
    --active_rows;
    for (size_t q = 0; q < candidates.size(); ++q) {
      const int i = candidates[q];
      double* const row = a + i * cols;
      if (used[i] || row[j] == 0.0) continue;
      const double f = row[j] * inv;
      row[j] = 0.0;
      int ci = count[i] - 1;
      // One pass over the pivot row's nonzeros: the update, the count of
      // fill-in and, in the eliminated columns (E | R), their lists extended.
      for (int t = 0; t < num_er; ++t) {
        const int c = nz_begin[t];
        const double old = row[c];
        row[c] = old - f * pivot[c];
        if (old == 0.0) {
          ++ci;
          w->column_rows[c].push_back(i);
        }
      }
      for (int t = num_er; t < num_nz; ++t) {
        const int c = nz_begin[t];
        const double old = row[c];
        ci += old == 0.0;
        row[c] = old - f * pivot[c];
      }
      active_nnz += ci - count[i];
      count[i] = ci;
    }
  }
  return true;
}

// The first `steps` steps of Gaussian elimination of the row-major A with
// complete pivoting (the pivot is the largest entry left; its search runs
// beside the previous step's update): U's first `steps` rows in A's upper
// part, the column order in *perm. The basis selection (Byröd et al.'s
// column pivoting): the pivot columns are the reducible monomials, the rest
// the basis. Half the arithmetic of a column-pivoted Householder QR, and the
// solvers as accurate (README, "Session 20"). False on a zero or non-finite
// pivot.
bool complete_pivot_lu(int steps, Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>* A,
                       std::vector<int>* perm) {
  const int m = static_cast<int>(A->rows()), n = static_cast<int>(A->cols());
  perm->resize(n);
  for (int j = 0; j < n; ++j) (*perm)[j] = j;
  double* const a = A->data();
  int bi = 0;
  Eigen::Index bj = 0;
  double best = 0.0;  // the first largest entry in row-major order, as within the steps
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      if (!(std::abs(a[i * n + j]) <= best)) best = std::abs(a[i * n + j]), bi = i, bj = j;
  for (int k = 0; k < steps; ++k) {
    if (!(best > 0.0) || !std::isfinite(best)) return false;
    if (bi != k) std::swap_ranges(a + k * n, a + (k + 1) * n, a + bi * n);
    if (bj != k) {
      for (int i = 0; i < m; ++i) std::swap(a[i * n + k], a[i * n + bj]);
      std::swap((*perm)[k], (*perm)[bj]);
    }
    const double* const pivot = a + k * n;
    const double inv = 1.0 / pivot[k];
    const int width = n - k - 1;
    best = 0.0;
    for (int i = k + 1; i < m; ++i) {
      double* const row = a + i * n;
      const double f = row[k] * inv;
      row[k] = 0.0;
      for (int j = k + 1; j < n; ++j) row[j] -= f * pivot[j];
      // The row's largest entry by packets; its column only for the best row.
      const double row_max = width > 0 ? Eigen::Map<const Eigen::VectorXd>(row + k + 1, width).cwiseAbs().maxCoeff() : 0.0;
      if (row_max > best) best = row_max, bi = i;
    }
    if (best > 0.0 && std::isfinite(best)) {
      Eigen::Map<const Eigen::VectorXd>(a + bi * n + k + 1, width).cwiseAbs().maxCoeff(&bj);
      bj += k + 1;
    }
  }
  return A->topRows(steps).allFinite();
}

}  // namespace

bool TemplateSolver::action_matrix(const std::vector<Polynomial>& eqs, Eigen::MatrixXd* M,
                                   Eigen::MatrixXd* S) const {
  if (static_cast<int>(eqs.size()) != t_.num_equations)
    throw std::invalid_argument("TemplateSolver: wrong number of equations");
  static thread_local RowMatrix C;
  static thread_local Elimination work;
  {
    const PhaseScope phase(Phase::kFill);
    fill(eqs, &C);
  }
  const int ne = t_.num_e, nr = t_.num_r, np = t_.num_p, dim = t_.dim, k = ne + nr;
  {
    const PhaseScope phase(Phase::kLU);
    index_columns(t_, term_offset_, C, k, &work);
    if (!eliminate_columns(&C, k, &work)) return false;
  }
  const PhaseScope phase(Phase::kBasis);

  // Eq 8: X_R = TR X_P, U_R2 and C_R2 gathered from the R pivot rows.
  Eigen::MatrixXd UR(nr, nr), TR(nr, np);
  for (int a = 0; a < nr; ++a) {
    const int row = work.pivot_row[ne + a];
    UR.row(a) = C.row(row).segment(ne, nr);
    TR.row(a) = -C.row(row).segment(k, np);
  }
  UR.triangularView<Eigen::Upper>().solveInPlace(TR);

  M->resize(dim, dim);
  if (!t_.basis_selection) {
    *S = Eigen::MatrixXd::Identity(np, dim);
    for (int i = 0; i < dim; ++i) {
      const int target = t_.action_target[i];
      M->row(i) = target >= k ? S->row(target - k) : TR.row(target - ne);
    }
    return M->allFinite();
  }
  // P-only rows: their elimination with complete pivoting sends the best
  // conditioned P monomials to the front (reducible), the last dim columns
  // form the basis.
  const int r = np - dim;
  static thread_local RowMatrix U;
  U.resize(t_.rows - k, np);
  for (int i = 0, a = 0; i < t_.rows; ++i)
    if (!work.used[i]) U.row(a++) = C.row(i).tail(np);
  std::vector<int> perm;
  if (r > U.rows() || !complete_pivot_lu(r, &U, &perm)) return false;
  if (r > 0 && !(std::abs(U(r - 1, r - 1)) > 0.0)) return false;
  Eigen::MatrixXd red = -U.block(0, r, r, dim);
  U.topLeftCorner(r, r).triangularView<Eigen::Upper>().solveInPlace(red);
  S->setZero(np, dim);
  std::vector<int> basis(dim);
  for (int i = 0; i < dim; ++i) {
    basis[i] = perm[r + i];
    (*S)(basis[i], i) = 1.0;
  }
  for (int j = 0; j < r; ++j) S->row(perm[j]) = red.row(j);
  // Rows of M whose target is an R monomial: TR.row · S, which S's unit rows
  // make TR's basis entries plus TR's reducible entries times red.
  std::vector<int> from_r;
  for (int i = 0; i < dim; ++i) {
    const int target = t_.action_target[basis[i]];
    if (target >= k)
      M->row(i) = S->row(target - k);
    else
      from_r.push_back(i);
  }
  const int m = static_cast<int>(from_r.size());
  Eigen::MatrixXd on_basis(m, dim), on_reducible(m, r);
  for (int q = 0; q < m; ++q) {
    const int a = t_.action_target[basis[from_r[q]]] - ne;
    for (int i = 0; i < dim; ++i) on_basis(q, i) = TR(a, basis[i]);
    for (int j = 0; j < r; ++j) on_reducible(q, j) = TR(a, perm[j]);
  }
  on_basis.noalias() += on_reducible * red;
  for (int q = 0; q < m; ++q) M->row(from_r[q]) = on_basis.row(q);
  return M->allFinite() && S->allFinite();
}

bool TemplateSolver::roots(const std::vector<Polynomial>& eqs, Roots* roots) const {
  Eigen::MatrixXd& M = roots->M;
  roots->values.clear();
  if (!action_matrix(eqs, &M, &roots->S)) return false;
  const PhaseScope phase(Phase::kEigenvalues);
  if (!roots->eigen.compute(M)) return false;
  const Eigen::VectorXcd& values = roots->eigen.eigenvalues();
  // For the action 1/x_a, an eigenvalue at 0 (to round-off) is a root at
  // x_a = infinity, which the template's closure holds and the problem does not;
  // round-off leaves them up to about 1e-7 of the largest (f_l_8pt_box).
  const double zero = t_.action_power == 1 ? 0.0 : 1e-6 * std::max(1.0, values.cwiseAbs().maxCoeff());
  for (int i = 0; i < t_.dim; ++i) {
    const std::complex<double> ev = values(i);
    // Real, or a near-real pair (round-off can split a double real root):
    // keep the real part of one of the pair.
    if (std::abs(ev.imag()) > 1e-8 * std::max(1.0, std::abs(ev.real()))) continue;
    if (ev.imag() < 0.0) continue;
    if (t_.action_power == 1)
      roots->values.push_back(ev.real());
    else if (std::abs(ev.real()) > zero)  // the action 1/x_a: x_a = 1 / eigenvalue
      roots->values.push_back(1.0 / ev.real());
  }
  return true;
}

bool TemplateSolver::solution_at(const Roots& roots, double value, Eigen::VectorXd* x) const {
  const PhaseScope phase(Phase::kRootRecovery);
  return solution_from(roots, roots.eigen.eigenvector(eigenvalue_at(value)), value, x);
}

bool TemplateSolver::solution_from(const Roots& roots, const Eigen::Ref<const Eigen::VectorXd>& v, double value,
                                   Eigen::VectorXd* x) const {
  Eigen::Index big;
  v.cwiseAbs().maxCoeff(&big);
  const Eigen::VectorXd b = v / v(big);  // the basis monomials, the largest at 1
  // Of X_P = S b only the monomial 1 and the variables: a root at infinity
  // has the monomial 1 at round-off of the others.
  const double one = roots.S.row(t_.unit_position).dot(b);
  double largest = 1.0;
  x->setZero(t_.nvars);
  for (int var = 0; var < t_.nvars; ++var) {
    if (var == t_.action_variable) continue;
    (*x)(var) = roots.S.row(t_.variable_position[var]).dot(b);
    largest = std::max(largest, std::abs((*x)(var)));
  }
  if (!(std::abs(one) > 1e-12 * largest)) return false;
  *x /= one;
  (*x)(t_.action_variable) = value;
  return x->allFinite();
}

int TemplateSolver::solve(const std::vector<Polynomial>& eqs,
                          std::vector<Eigen::VectorXd>* solutions) const {
  static thread_local Roots r;
  if (!roots(eqs, &r)) return 0;
  const PhaseScope phase(Phase::kRootRecovery);
  // The eigenvectors of all real roots in one batch (real_eigenpairs.h).
  const int count = static_cast<int>(r.values.size());
  static thread_local std::vector<double> mus;
  static thread_local Eigen::MatrixXd V;
  mus.resize(count);
  for (int i = 0; i < count; ++i) mus[i] = eigenvalue_at(r.values[i]);
  r.eigen.eigenvectors(mus.data(), count, &V);
  int found = 0;
  Eigen::VectorXd x;
  for (int i = 0; i < count; ++i) {
    if (!solution_from(r, V.col(i), r.values[i], &x)) continue;
    solutions->push_back(x);
    ++found;
  }
  return found;
}

}  // namespace radialinit::poly
