// Numeric multivariate polynomials as dense coefficient vectors over all
// monomials of degree <= D in n variables (graded order, see MonomialSpace).
// Used at run time to build a problem's equations from data before they are
// poured into an elimination template.
#pragma once

#include <limits>
#include <memory>
#include <vector>

namespace radialinit::poly {

// All monomials of total degree <= max_degree in nvars variables, indexed by
// increasing degree (within a degree: the order of generation, fixed). Holds a
// product table so that multiplying two monomials is one lookup.
class MonomialSpace {
 public:
  MonomialSpace(int nvars, int max_degree);
  int nvars() const { return nvars_; }
  int max_degree() const { return max_degree_; }
  int size() const { return static_cast<int>(degree_.size()); }
  int degree(int i) const { return degree_[i]; }
  const int* exponents(int i) const { return &exponents_[static_cast<size_t>(i) * nvars_]; }
  // Index of the monomial with these exponents (throws if degree > max_degree). O(1).
  int index(const int* exps) const;
  // Index of the product of monomials i and j, -1 if its degree exceeds max_degree.
  int product(int i, int j) const { return product_[static_cast<size_t>(i) * size() + j]; }
  int variable(int v) const;  // index of x_v
  int one() const { return 0; }
  // Monomial i's mixed-radix code (digit v: the exponent of x_v, base
  // max_degree + 1): a product's code is the sum of its factors' codes while
  // its degree stays within the space. codes() bounds them; index_of_code
  // inverts code_of.
  int code_of(int i) const { return code(exponents(i)); }
  int codes() const { return static_cast<int>(lookup_.size()); }
  int index_of_code(int c) const { return lookup_[c]; }

 private:
  int code(const int* exps) const;  // mixed-radix code of an exponent vector
  int nvars_, max_degree_;
  std::vector<int> exponents_, degree_, product_, lookup_;  // lookup_: code -> index
};

class Polynomial {
 public:
  explicit Polynomial(const MonomialSpace& space) : space_(&space), c_(space.size(), 0.0) {}
  static Polynomial constant(const MonomialSpace& space, double value);
  static Polynomial variable(const MonomialSpace& space, int v);

  const MonomialSpace& space() const { return *space_; }
  double& operator[](int i) { return c_[i]; }
  double operator[](int i) const { return c_[i]; }
  double coefficient(const int* exps) const { return c_[space_->index(exps)]; }
  double evaluate(const double* x) const;
  double max_abs() const;
  Polynomial derivative(int v) const;

  Polynomial& operator+=(const Polynomial& o);
  Polynomial& operator-=(const Polynomial& o);
  Polynomial& operator*=(double s);
  // Throws std::domain_error if the product has degree > max_degree.
  friend Polynomial operator*(const Polynomial& a, const Polynomial& b);
  friend Polynomial operator+(Polynomial a, const Polynomial& b) { return a += b; }
  friend Polynomial operator-(Polynomial a, const Polynomial& b) { return a -= b; }
  friend Polynomial operator*(Polynomial a, double s) { return a *= s; }
  friend Polynomial operator*(double s, Polynomial a) { return a *= s; }
  Polynomial operator-() const { return *this * -1.0; }

 private:
  const MonomialSpace* space_;
  std::vector<double> c_;
};

// Newton's method on a square system eqs(x) = 0 (the Jacobian's polynomials
// are formed once). polish(): at most `iterations` steps from x, in place; a
// step is kept only if it lowers the residual norm.
class NewtonPolisher {
 public:
  // At most kMaxVars equations in as many unknowns, degree <= 15.
  explicit NewtonPolisher(const std::vector<Polynomial>& eqs);
  void polish(double* x, int iterations) const;

  static constexpr int kMaxVars = 8;
  static constexpr double kRoundoff = 8.0 * std::numeric_limits<double>::epsilon();

 private:
  struct Terms {  // a polynomial as its nonzero terms, for fast evaluation
    std::vector<int> exponents;  // nvars per term
    std::vector<double> coefficient;
  };
  // The value at x (powers: x_v^k at [v * 16 + k]) and, if `gradient` is not
  // null, the partial derivatives, in one pass over the terms.
  double evaluate(const Terms& t, const double* powers, double* gradient, double* magnitude) const;
  void powers(const double* x, double* out) const;

  int nvars_, max_degree_;
  std::vector<Terms> eqs_;
};

// The monomial x^e at x (exponents e[0..nvars-1], small: repeated products).
inline double monomial_value(const int* exponents, const double* x, int nvars) {
  double value = 1.0;
  for (int v = 0; v < nvars; ++v)
    for (int e = 0; e < exponents[v]; ++e) value *= x[v];
  return value;
}

// Determinant of a 3x3 matrix of polynomials (row-major m[0..8]).
Polynomial det3(const Polynomial* m);

}  // namespace radialinit::poly
