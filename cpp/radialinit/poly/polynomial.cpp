#include "radialinit/poly/polynomial.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace radialinit::poly {

namespace {

// Exponent vectors of degree exactly d in n variables, appended to out.
void append_degree(int n, int d, std::vector<int>* cur, int var, std::vector<int>* out) {
  if (var == n - 1) {
    (*cur)[var] = d;
    out->insert(out->end(), cur->begin(), cur->end());
    return;
  }
  for (int k = d; k >= 0; --k) {
    (*cur)[var] = k;
    append_degree(n, d - k, cur, var + 1, out);
  }
}

}  // namespace

MonomialSpace::MonomialSpace(int nvars, int max_degree) : nvars_(nvars), max_degree_(max_degree) {
  if (nvars < 1 || max_degree < 0) throw std::invalid_argument("MonomialSpace: bad size");
  std::vector<int> cur(nvars, 0);
  for (int d = 0; d <= max_degree; ++d) append_degree(nvars, d, &cur, 0, &exponents_);
  const int m = static_cast<int>(exponents_.size()) / nvars;
  degree_.resize(m);
  for (int i = 0; i < m; ++i) {
    int s = 0;
    for (int v = 0; v < nvars; ++v) s += exponents_[static_cast<size_t>(i) * nvars + v];
    degree_[i] = s;
  }
  product_.assign(static_cast<size_t>(m) * m, -1);
  std::vector<int> e(nvars);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      if (degree_[i] + degree_[j] > max_degree) continue;
      for (int v = 0; v < nvars; ++v) e[v] = exponents(i)[v] + exponents(j)[v];
      product_[static_cast<size_t>(i) * m + j] = index(e.data());
    }
}

int MonomialSpace::index(const int* exps) const {
  // Linear search per degree block is fast enough (called at set-up only).
  int d = 0;
  for (int v = 0; v < nvars_; ++v) d += exps[v];
  if (d > max_degree_) throw std::domain_error("monomial degree exceeds the space");
  for (int i = 0; i < size(); ++i) {
    if (degree_[i] != d) continue;
    bool same = true;
    for (int v = 0; v < nvars_ && same; ++v) same = exponents(i)[v] == exps[v];
    if (same) return i;
  }
  throw std::logic_error("monomial not found");
}

int MonomialSpace::variable(int v) const {
  std::vector<int> e(nvars_, 0);
  e[v] = 1;
  return index(e.data());
}

Polynomial Polynomial::constant(const MonomialSpace& space, double value) {
  Polynomial p(space);
  p.c_[space.one()] = value;
  return p;
}

Polynomial Polynomial::variable(const MonomialSpace& space, int v) {
  Polynomial p(space);
  p.c_[space.variable(v)] = 1.0;
  return p;
}

double Polynomial::evaluate(const double* x) const {
  double sum = 0.0;
  for (int i = 0; i < space_->size(); ++i) {
    if (c_[i] == 0.0) continue;
    double term = c_[i];
    const int* e = space_->exponents(i);
    for (int v = 0; v < space_->nvars(); ++v)
      for (int k = 0; k < e[v]; ++k) term *= x[v];
    sum += term;
  }
  return sum;
}

double Polynomial::max_abs() const {
  double m = 0.0;
  for (double x : c_) m = std::max(m, std::abs(x));
  return m;
}

Polynomial Polynomial::derivative(int v) const {
  Polynomial d(*space_);
  std::vector<int> e(space_->nvars());
  for (int i = 0; i < space_->size(); ++i) {
    const int* ei = space_->exponents(i);
    if (c_[i] == 0.0 || ei[v] == 0) continue;
    std::copy(ei, ei + space_->nvars(), e.begin());
    e[v] -= 1;
    d.c_[space_->index(e.data())] += ei[v] * c_[i];
  }
  return d;
}

Polynomial& Polynomial::operator+=(const Polynomial& o) {
  for (size_t i = 0; i < c_.size(); ++i) c_[i] += o.c_[i];
  return *this;
}

Polynomial& Polynomial::operator-=(const Polynomial& o) {
  for (size_t i = 0; i < c_.size(); ++i) c_[i] -= o.c_[i];
  return *this;
}

Polynomial& Polynomial::operator*=(double s) {
  for (double& x : c_) x *= s;
  return *this;
}

Polynomial operator*(const Polynomial& a, const Polynomial& b) {
  const MonomialSpace& s = a.space();
  Polynomial out(s);
  const int m = s.size();
  for (int i = 0; i < m; ++i) {
    if (a.c_[i] == 0.0) continue;
    for (int j = 0; j < m; ++j) {
      if (b.c_[j] == 0.0) continue;
      const int k = s.product(i, j);
      if (k < 0) throw std::domain_error("polynomial product exceeds the monomial space");
      out.c_[k] += a.c_[i] * b.c_[j];
    }
  }
  return out;
}

NewtonPolisher::NewtonPolisher(const std::vector<Polynomial>& eqs) : eqs_(eqs) {
  const int n = static_cast<int>(eqs.size());
  if (n == 0 || eqs[0].space().nvars() != n) throw std::invalid_argument("NewtonPolisher: not square");
  for (const Polynomial& f : eqs)
    for (int v = 0; v < n; ++v) jacobian_.push_back(f.derivative(v));
}

double NewtonPolisher::residual(const double* x, double* r) const {
  double s = 0.0;
  for (size_t i = 0; i < eqs_.size(); ++i) {
    r[i] = eqs_[i].evaluate(x);
    s += r[i] * r[i];
  }
  return s;
}

void NewtonPolisher::polish(double* x, int iterations) const {
  const int n = static_cast<int>(eqs_.size());
  Eigen::VectorXd r(n), rn(n), xv = Eigen::Map<Eigen::VectorXd>(x, n);
  double res = residual(xv.data(), r.data());
  Eigen::MatrixXd J(n, n);
  for (int it = 0; it < iterations && res > 0.0; ++it) {
    for (int i = 0; i < n; ++i)
      for (int v = 0; v < n; ++v) J(i, v) = jacobian_[static_cast<size_t>(i) * n + v].evaluate(xv.data());
    const Eigen::VectorXd next = xv - J.partialPivLu().solve(r);
    if (!next.allFinite()) break;
    const double res_next = residual(next.data(), rn.data());
    if (!(res_next < res)) break;
    xv = next;
    r = rn;
    res = res_next;
  }
  Eigen::Map<Eigen::VectorXd>(x, n) = xv;
}

Polynomial det3(const Polynomial* m) {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
         m[2] * (m[3] * m[7] - m[4] * m[6]);
}

}  // namespace radialinit::poly
