#include "radialinit/poly/unit_row_chains.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace radialinit::poly {

namespace {

// The column of row i's single entry 1, or -1 if row i is not a unit row.
int unit_column(const Eigen::MatrixXd& M, int i) {
  int column = -1;
  for (int j = 0; j < M.cols(); ++j) {
    if (M(i, j) == 0.0) continue;
    if (M(i, j) != 1.0 || column >= 0) return -1;
    column = j;
  }
  return column;
}

}  // namespace

bool UnitRowChains::build(const Eigen::MatrixXd& M) {
  const int n = static_cast<int>(M.rows());
  std::vector<int>& next = next_;
  std::vector<int>& position = position_;
  next.resize(n);
  position.assign(n, -1);
  dense_.clear();
  for (int i = 0; i < n; ++i) {
    next[i] = unit_column(M, i);
    if (next[i] < 0) {
      position[i] = static_cast<int>(dense_.size());
      dense_.push_back(i);
      if (dense_.size() > kMaxDenseShare * n) return false;
    }
  }
  if (dense_.empty()) return false;
  pivot_.resize(dense_.size());
  scale_ = M.cwiseAbs().maxCoeff();
  frobenius_ = M.norm();
  head_.assign(n, -1);
  length_.assign(n, 0);
  max_length_ = 0;
  for (int i = 0; i < n; ++i) {
    int j = i, steps = 0;
    while (next[j] >= 0 && steps <= n) j = next[j], ++steps;
    if (steps > n) return false;  // a cycle of unit rows
    head_[i] = position[j];
    length_[i] = steps;
    max_length_ = std::max(max_length_, steps);
  }
  if (max_length_ >= kMaxLength) return false;
  // M's dense rows with the columns grouped by chain end: P's column b sums
  // the group of b, each column weighted by μ^-L.
  const int d = static_cast<int>(dense_.size());
  std::vector<int>& order = order_;
  order.resize(n);
  for (int j = 0; j < n; ++j) order[j] = j;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return head_[a] < head_[b]; });
  group_start_.assign(d + 1, 0);
  for (int j = 0; j < n; ++j) ++group_start_[head_[j] + 1];
  for (int b = 0; b < d; ++b) group_start_[b + 1] += group_start_[b];
  grouped_.resize(d, n);
  grouped_length_.resize(n);
  for (int k = 0; k < n; ++k) {
    grouped_length_[k] = length_[order[k]];
    for (int a = 0; a < d; ++a) grouped_(a, k) = M(dense_[a], order[k]);
  }
  return true;
}

bool UnitRowChains::eigenvector(double mu, Eigen::VectorXd* v) const {
  const int n = static_cast<int>(head_.size()), d = static_cast<int>(dense_.size());
  if (!(std::abs(mu) > 1e-8 * scale_)) return false;
  double power[kMaxLength];
  power[0] = 1.0;
  for (int k = 1; k <= max_length_; ++k) power[k] = power[k - 1] / mu;
  if (!std::isfinite(power[max_length_]) || std::abs(power[max_length_]) > 1e100) return false;
  Eigen::MatrixXd& P = P_;
  P.setZero(d, d);
  for (int b = 0; b < d; ++b) {
    for (int k = group_start_[b]; k < group_start_[b + 1]; ++k)
      P.col(b) += grouped_.col(k) * power[grouped_length_[k]];
    P(b, b) -= mu;
  }
  P0_ = P;
  // LU with partial pivoting; a zero pivot (P exactly singular) becomes tiny.
  const double tiny = std::numeric_limits<double>::epsilon() * std::max(1.0, P.cwiseAbs().maxCoeff());
  std::vector<int>& pivot = pivot_;
  for (int k = 0; k < d; ++k) {
    Eigen::Index q;
    P.col(k).tail(d - k).cwiseAbs().maxCoeff(&q);
    pivot[k] = k + static_cast<int>(q);
    if (pivot[k] != k) P.row(k).swap(P.row(pivot[k]));
    if (P(k, k) == 0.0) P(k, k) = tiny;
    P.col(k).tail(d - k - 1) /= P(k, k);
    P.bottomRightCorner(d - k - 1, d - k - 1).noalias() -= P.col(k).tail(d - k - 1) * P.row(k).tail(d - k - 1);
  }
  // Two steps of inverse iteration from a vector with distinct entries.
  Eigen::VectorXd& w = w_;
  w = Eigen::VectorXd::LinSpaced(d, 1.0, 2.0);
  for (int step = 0; step < 2; ++step) {
    for (int k = 0; k < d; ++k) std::swap(w(k), w(pivot[k]));
    P.triangularView<Eigen::UnitLower>().solveInPlace(w);
    P.triangularView<Eigen::Upper>().solveInPlace(w);
    const double norm = w.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) return false;
    w /= norm;
  }
  v->resize(n);
  for (int i = 0; i < n; ++i) (*v)(i) = w(head_[i]) * power[length_[i]];
  const double norm = v->norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return false;
  // The unit rows hold to round-off by construction; M v - μ v is P(μ) w on
  // the dense rows. Near μ = 0 the powers μ^-L amplify P's round-off: there
  // the residual is large and another method takes over.
  if (!((P0_ * w).norm() <= kMaxResidual * frobenius_ * norm)) return false;
  *v /= norm;
  return true;
}

}  // namespace radialinit::poly
