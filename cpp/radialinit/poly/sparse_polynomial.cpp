#include "radialinit/poly/sparse_polynomial.h"

#include <algorithm>
#include <stdexcept>

namespace radialinit::poly {

SparsePolynomial SparsePolynomial::constant(const MonomialSpace& space, double value) {
  SparsePolynomial p;
  if (value != 0.0) p.add_term(space, space.one(), value);
  return p;
}

SparsePolynomial SparsePolynomial::variable(const MonomialSpace& space, int v) {
  SparsePolynomial p;
  p.add_term(space, space.variable(v), 1.0);
  return p;
}

void SparsePolynomial::add_term(const MonomialSpace& space, int index, double value) {
  code.push_back(space.code_of(index));
  coefficient.push_back(value);
  degree = std::max(degree, space.degree(index));
}

TermAccumulator::TermAccumulator(const MonomialSpace& space)
    : space_(&space), sum_(space.codes(), 0.0), seen_(space.codes(), 0) {}

inline void TermAccumulator::touch(int code, double value) {
  if (!seen_[code]) {
    seen_[code] = 1;
    touched_.push_back(code);
  }
  sum_[code] += value;
}

void TermAccumulator::add(const SparsePolynomial& a, double scale) {
  for (std::size_t p = 0; p < a.code.size(); ++p) touch(a.code[p], scale * a.coefficient[p]);
  degree_ = std::max(degree_, a.degree);
}

void TermAccumulator::add_product(const SparsePolynomial& a, const SparsePolynomial& b, double scale) {
  if (a.code.empty() || b.code.empty()) return;
  // Within the space's degree no exponent digit carries, so codes add.
  if (a.degree + b.degree > space_->max_degree())
    throw std::domain_error("polynomial product exceeds the monomial space");
  for (std::size_t p = 0; p < a.code.size(); ++p) {
    const double ap = scale * a.coefficient[p];
    const int ca = a.code[p];
    for (std::size_t q = 0; q < b.code.size(); ++q) touch(ca + b.code[q], ap * b.coefficient[q]);
  }
  degree_ = std::max(degree_, a.degree + b.degree);
}

SparsePolynomial TermAccumulator::take() {
  SparsePolynomial out;
  out.code.reserve(touched_.size());
  out.coefficient.reserve(touched_.size());
  for (const int c : touched_) {
    if (sum_[c] != 0.0) {
      out.code.push_back(c);
      out.coefficient.push_back(sum_[c]);
    }
    sum_[c] = 0.0;
    seen_[c] = 0;
  }
  out.degree = degree_;
  touched_.clear();
  degree_ = 0;
  return out;
}

Polynomial TermAccumulator::take_dense() {
  Polynomial out(*space_);
  for (const int c : touched_) {
    out[space_->index_of_code(c)] = sum_[c];
    sum_[c] = 0.0;
    seen_[c] = 0;
  }
  touched_.clear();
  degree_ = 0;
  return out;
}

Polynomial det3(TermAccumulator& acc, const SparsePolynomial* m) {
  // Column j's cofactor of the first row: m[a] m[b] - m[c] m[d].
  const int cofactor[3][4] = {{4, 8, 5, 7}, {5, 6, 3, 8}, {3, 7, 4, 6}};
  SparsePolynomial minors[3];
  for (int j = 0; j < 3; ++j) {
    acc.add_product(m[cofactor[j][0]], m[cofactor[j][1]]);
    acc.add_product(m[cofactor[j][2]], m[cofactor[j][3]], -1.0);
    minors[j] = acc.take();
  }
  for (int j = 0; j < 3; ++j) acc.add_product(m[j], minors[j]);
  return acc.take_dense();
}

}  // namespace radialinit::poly
