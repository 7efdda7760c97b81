// Polynomials as their nonzero terms over a MonomialSpace, for building a
// solver's equations from data in time proportional to their terms: a dense
// Polynomial of the degree-9 space of e_l_6pt's E32 = 1 chart has 715
// coefficients, of which its equations use a few dozen. Terms are kept by
// monomial code (MonomialSpace::code_of), so that a product of two terms is
// one addition, with no table lookup.
#pragma once

#include <vector>

#include "radialinit/poly/polynomial.h"

namespace radialinit::poly {

struct SparsePolynomial {
  std::vector<int> code;  // monomial codes, distinct
  std::vector<double> coefficient;
  int degree = 0;  // at least the largest of its terms' degrees

  static SparsePolynomial constant(const MonomialSpace& space, double value);
  static SparsePolynomial variable(const MonomialSpace& space, int v);
  // Appends the term of monomial `index`, which must be new.
  void add_term(const MonomialSpace& space, int index, double value);
};

// Sums of (products of) SparsePolynomials, gathered on a dense scratch over
// the codes of the space so that like terms meet in O(1).
class TermAccumulator {
 public:
  explicit TermAccumulator(const MonomialSpace& space);

  void add(const SparsePolynomial& a, double scale = 1.0);
  // Throws std::domain_error if the product's degree leaves the space.
  void add_product(const SparsePolynomial& a, const SparsePolynomial& b, double scale = 1.0);

  // The sum so far (its exact zeros dropped), and the accumulator emptied.
  SparsePolynomial take();
  Polynomial take_dense();

 private:
  void touch(int code, double value);
  const MonomialSpace* space_;
  std::vector<double> sum_;
  std::vector<char> seen_;
  std::vector<int> touched_;
  int degree_ = 0;
};

// Determinant of a 3x3 matrix of SparsePolynomials (row-major m[0..8]), by
// its first row's cofactors: det3 of polynomial.h on the sparse terms. `acc`
// must be empty and over the space of m; it is left empty.
Polynomial det3(TermAccumulator& acc, const SparsePolynomial* m);

}  // namespace radialinit::poly
