// poly::NewtonPolisher on a system with a known root: from a start 1e-3 away
// it must reach the root to round-off (it solves with the exact Jacobian, each
// partial derivative formed from the terms' powers in one pass), and from the
// root it must stay there. poly::TermAccumulator (sparse_polynomial.h) against
// the dense Polynomial arithmetic: the same sums of products and determinants,
// and a product past the space's degree refused. Seeded: the same numbers on every run.
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "radialinit/poly/polynomial.h"
#include "radialinit/poly/sparse_polynomial.h"
#include "test_support.h"

namespace {

using radialinit::poly::MonomialSpace;
using radialinit::poly::NewtonPolisher;
using radialinit::poly::Polynomial;
using radialinit::poly::SparsePolynomial;
using radialinit::poly::TermAccumulator;

// Four equations of degrees 2, 3, 3, 5 in four unknowns (the degrees of
// f_l1l2_9pt's reduced system) with random coefficients, shifted so that
// `root` solves them all.
std::vector<Polynomial> system_through(const MonomialSpace& s, const double* root, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  const int degrees[4] = {2, 3, 3, 5};
  std::vector<Polynomial> eqs;
  for (const int degree : degrees) {
    Polynomial f(s);
    for (int i = 0; i < s.size(); ++i)
      if (s.degree(i) <= degree) f[i] = normal(rng);
    f -= Polynomial::constant(s, f.evaluate(root));
    eqs.push_back(f);
  }
  return eqs;
}

void test_newton_reaches_the_root() {
  const MonomialSpace s(4, 5);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  int converged = 0, stayed = 0;
  constexpr int kSystems = 200;
  for (int k = 0; k < kSystems; ++k) {
    double root[4], x[4];
    for (double& r : root) r = uniform(rng);
    const std::vector<Polynomial> eqs = system_through(s, root, rng);
    const NewtonPolisher newton(eqs);
    for (int v = 0; v < 4; ++v) x[v] = root[v] + 1e-3 * uniform(rng);
    newton.polish(x, 8);
    double err = 0.0;
    for (int v = 0; v < 4; ++v) err = std::max(err, std::abs(x[v] - root[v]));
    converged += err < 1e-12;
    for (int v = 0; v < 4; ++v) x[v] = root[v];
    newton.polish(x, 8);
    err = 0.0;
    for (int v = 0; v < 4; ++v) err = std::max(err, std::abs(x[v] - root[v]));
    stayed += err < 1e-13;
  }
  std::printf("NewtonPolisher: %d of %d starts 1e-3 away reached the root to 1e-12, %d stayed at it\n",
              converged, kSystems, stayed);
  // A start 1e-3 away fails to converge only on a near-singular Jacobian.
  CHECK(converged >= kSystems * 97 / 100, "%d of %d converged", converged, kSystems);
  CHECK(stayed == kSystems, "%d of %d stayed at the root", stayed, kSystems);
}

// A random polynomial of `terms` distinct monomials of degree <= `degree`, in
// both representations.
void random_pair(const MonomialSpace& s, int degree, int terms, std::mt19937_64& rng, Polynomial* dense,
                 SparsePolynomial* sparse) {
  std::normal_distribution<double> normal;
  std::uniform_int_distribution<int> pick(0, s.size() - 1);
  *dense = Polynomial(s);
  *sparse = SparsePolynomial();
  while (static_cast<int>(sparse->code.size()) < terms) {
    const int i = pick(rng);
    if (s.degree(i) > degree || (*dense)[i] != 0.0) continue;
    const double c = normal(rng);
    (*dense)[i] = c;
    sparse->add_term(s, i, c);
  }
}

void test_sparse_products_match_dense() {
  const MonomialSpace s(4, 9);  // e_l_6pt's E32 = 1 space
  std::mt19937_64 rng(12);
  TermAccumulator acc(s);
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    // a b + 2 c d - e, as the cubic constraints' sums of products are built;
    // then that sum (taken sparse) times f, which reuses the codes of a product.
    Polynomial a(s), b(s), c(s), d(s), e(s), f(s);
    SparsePolynomial sa, sb, sc, sd, se, sf;
    random_pair(s, 2, 9, rng, &a, &sa);
    random_pair(s, 3, 20, rng, &b, &sb);
    random_pair(s, 1, 4, rng, &c, &sc);
    random_pair(s, 4, 30, rng, &d, &sd);
    random_pair(s, 5, 15, rng, &e, &se);
    random_pair(s, 3, 10, rng, &f, &sf);
    acc.add_product(sa, sb);
    acc.add_product(sc, sd, 2.0);
    acc.add(se, -1.0);
    const SparsePolynomial sum = acc.take();
    acc.add_product(sum, sf);
    const Polynomial got = acc.take_dense();
    const Polynomial want = (a * b + 2.0 * (c * d) - e) * f;
    for (int i = 0; i < s.size(); ++i) worst = std::max(worst, std::abs(got[i] - want[i]));
  }
  // det3 on the sparse terms against det3 of polynomial.h, entries of degree <= 3.
  for (int k = 0; k < 100; ++k) {
    std::vector<Polynomial> dense(9, Polynomial(s));
    std::vector<SparsePolynomial> sparse(9);
    for (int e = 0; e < 9; ++e) random_pair(s, 3, 8, rng, &dense[e], &sparse[e]);
    const Polynomial got = radialinit::poly::det3(acc, sparse.data());
    const Polynomial want = radialinit::poly::det3(dense.data());
    for (int i = 0; i < s.size(); ++i) worst = std::max(worst, std::abs(got[i] - want[i]));
  }
  std::printf("TermAccumulator: largest difference to the dense products and det3 %.1e\n", worst);
  CHECK(worst < 1e-12, "sparse and dense products differ by %.1e", worst);
  // Degree 5 times degree 5 leaves the degree-9 space: a carry between
  // exponent digits would alias another monomial, so it must throw.
  Polynomial a(s);
  SparsePolynomial sa;
  random_pair(s, 5, 3, rng, &a, &sa);
  sa.add_term(s, s.index(std::vector<int>{5, 0, 0, 0}.data()), 1.0);
  bool threw = false;
  try {
    acc.add_product(sa, sa);
  } catch (const std::domain_error&) {
    threw = true;
  }
  CHECK(threw, "a product of degree 10 in the degree-9 space was accepted");
}

}  // namespace

int main() {
  test_newton_reaches_the_root();
  test_sparse_products_match_dense();
  return radialinit_test::finish("test_polynomial");
}
