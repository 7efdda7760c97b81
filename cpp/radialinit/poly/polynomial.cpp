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
  int codes = 1;
  for (int v = 0; v < nvars; ++v) codes *= max_degree + 1;
  lookup_.assign(codes, -1);
  for (int i = 0; i < m; ++i) lookup_[code(exponents(i))] = i;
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

int MonomialSpace::code(const int* exps) const {
  int c = 0;
  for (int v = nvars_ - 1; v >= 0; --v) c = c * (max_degree_ + 1) + exps[v];
  return c;
}

int MonomialSpace::index(const int* exps) const {
  int d = 0;
  for (int v = 0; v < nvars_; ++v) {
    if (exps[v] < 0) throw std::domain_error("negative exponent");
    d += exps[v];
  }
  if (d > max_degree_) throw std::domain_error("monomial degree exceeds the space");
  return lookup_[code(exps)];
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
  const int n = space_->nvars(), D = space_->max_degree();
  double powers[16 * 16];
  if (n > 16 || D > 15) throw std::length_error("Polynomial::evaluate: space too large");
  for (int v = 0; v < n; ++v) {
    powers[v * 16] = 1.0;
    for (int k = 1; k <= D; ++k) powers[v * 16 + k] = powers[v * 16 + k - 1] * x[v];
  }
  double sum = 0.0;
  for (int i = 0; i < space_->size(); ++i) {
    if (c_[i] == 0.0) continue;
    double term = c_[i];
    const int* e = space_->exponents(i);
    for (int v = 0; v < n; ++v) term *= powers[v * 16 + e[v]];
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
  int nb = 0;
  int bi[512];
  double bv[512];
  for (int j = 0; j < m; ++j)
    if (b.c_[j] != 0.0) {
      if (nb == 512) throw std::length_error("polynomial too dense for operator*");
      bi[nb] = j;
      bv[nb++] = b.c_[j];
    }
  for (int i = 0; i < m; ++i) {
    const double ai = a.c_[i];
    if (ai == 0.0) continue;
    for (int q = 0; q < nb; ++q) {
      const int k = s.product(i, bi[q]);
      if (k < 0) throw std::domain_error("polynomial product exceeds the monomial space");
      out.c_[k] += ai * bv[q];
    }
  }
  return out;
}

NewtonPolisher::NewtonPolisher(const std::vector<Polynomial>& eqs)
    : nvars_(eqs.at(0).space().nvars()), max_degree_(eqs.at(0).space().max_degree()) {
  if (nvars_ != static_cast<int>(eqs.size())) throw std::invalid_argument("NewtonPolisher: not square");
  if (nvars_ > kMaxVars) throw std::length_error("NewtonPolisher: too many unknowns");
  if (max_degree_ > 15) throw std::length_error("NewtonPolisher: degree too high");
  for (const Polynomial& f : eqs) {
    const MonomialSpace& space = f.space();
    Terms t;
    for (int i = 0; i < space.size(); ++i)
      if (f[i] != 0.0) {
        t.exponents.insert(t.exponents.end(), space.exponents(i), space.exponents(i) + nvars_);
        t.coefficient.push_back(f[i]);
      }
    eqs_.push_back(std::move(t));
  }
}

void NewtonPolisher::powers(const double* x, double* out) const {
  for (int v = 0; v < nvars_; ++v) {
    out[v * 16] = 1.0;
    for (int k = 1; k <= max_degree_; ++k) out[v * 16 + k] = out[v * 16 + k - 1] * x[v];
  }
}

double NewtonPolisher::evaluate(const Terms& t, const double* pw, double* gradient, double* magnitude) const {
  const int n = nvars_;
  if (gradient != nullptr) std::fill(gradient, gradient + n, 0.0);
  double sum = 0.0, size = 0.0, factor[kMaxVars], prefix[kMaxVars + 1];
  for (size_t q = 0; q < t.coefficient.size(); ++q) {
    const int* e = &t.exponents[q * n];
    prefix[0] = t.coefficient[q];
    for (int v = 0; v < n; ++v) prefix[v + 1] = prefix[v] * (factor[v] = pw[v * 16 + e[v]]);
    sum += prefix[n];
    size += std::abs(prefix[n]);
    if (gradient == nullptr) continue;
    // d/dx_v: the product of the other factors (prefix × suffix) times e_v x_v^(e_v - 1).
    double suffix = 1.0;
    for (int v = n - 1; v >= 0; --v) {
      if (e[v] > 0) gradient[v] += prefix[v] * suffix * e[v] * pw[v * 16 + e[v] - 1];
      suffix *= factor[v];
    }
  }
  *magnitude = size;
  return sum;
}

void NewtonPolisher::polish(double* x, int iterations) const {
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxVars, 1>;
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, kMaxVars, kMaxVars>;
  const int n = nvars_;
  double pw[16 * kMaxVars];
  Vector xv = Eigen::Map<Vector>(x, n), r(n), rn(n), next(n);
  Matrix J(n, n);
  // The residual and the Jacobian at xv; the squared residual norm. *at_roundoff:
  // whether every residual is within a few ulps of the sum of its terms' sizes,
  // where a Newton step has nothing left to correct.
  bool at_roundoff = false;
  const auto linearize = [&](const Vector& at, Vector* res, Matrix* jac) {
    powers(at.data(), pw);
    at_roundoff = true;
    for (int i = 0; i < n; ++i) {
      double size;
      (*res)(i) = evaluate(eqs_[i], pw, jac != nullptr ? jac->row(i).data() : nullptr, &size);
      at_roundoff = at_roundoff && std::abs((*res)(i)) <= kRoundoff * size;
    }
    return res->squaredNorm();
  };
  double res = linearize(xv, &r, &J);
  for (int it = 0; it < iterations && res > 0.0 && !at_roundoff; ++it) {
    const Vector step = J.partialPivLu().solve(r);
    next = xv - step;
    if (!next.allFinite()) break;
    const double res_next = linearize(next, &rn, nullptr);
    if (!(res_next < res)) break;
    xv = next;
    r = rn;
    res = res_next;
    if (at_roundoff || step.norm() <= 1e-15 * (1.0 + xv.norm())) break;
    if (it + 1 < iterations) linearize(xv, &r, &J);
  }
  Eigen::Map<Vector>(x, n) = xv;
}

Polynomial det3(const Polynomial* m) {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
         m[2] * (m[3] * m[7] - m[4] * m[6]);
}

}  // namespace radialinit::poly
