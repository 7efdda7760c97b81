// poly::NewtonPolisher on a system with a known root: from a start 1e-3 away
// it must reach the root to round-off (it solves with the exact Jacobian, each
// partial derivative formed from the terms' powers in one pass), and from the
// root it must stay there. Seeded: the same numbers on every run.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "radialinit/poly/polynomial.h"
#include "test_support.h"

namespace {

using radialinit::poly::MonomialSpace;
using radialinit::poly::NewtonPolisher;
using radialinit::poly::Polynomial;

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

}  // namespace

int main() {
  test_newton_reaches_the_root();
  return radialinit_test::finish("test_polynomial");
}
