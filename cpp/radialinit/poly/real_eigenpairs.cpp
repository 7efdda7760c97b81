#include "radialinit/poly/real_eigenpairs.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

namespace radialinit::poly {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Eigenvalues of [[a, b], [c, d]].
void two_by_two(double a, double b, double c, double d, std::complex<double>* w1,
                std::complex<double>* w2) {
  const double p = 0.5 * (a - d), disc = p * p + b * c;
  const double mean = 0.5 * (a + d);
  if (disc >= 0.0) {
    // The root of larger magnitude first, the other from the product (no cancellation).
    const double r = mean + std::copysign(std::sqrt(disc), mean == 0.0 ? 1.0 : mean);
    const double det = a * d - b * c;
    *w1 = r;
    *w2 = r != 0.0 ? det / r : mean - (r - mean);
  } else {
    const double im = std::sqrt(-disc);
    *w1 = {mean, im};
    *w2 = {mean, -im};
  }
}

// Householder reflector I - tau v vᵀ with v = (1, v1, v2) mapping (x, y, z) to
// (beta, 0, 0); false when (x, y, z) = 0 (nothing to do).
bool reflector3(double x, double y, double z, double* v1, double* v2, double* tau) {
  const double alpha = std::sqrt(x * x + y * y + z * z);
  if (alpha == 0.0) return false;
  const double beta = -std::copysign(alpha, x);
  const double u0 = x - beta;
  *v1 = y / u0;
  *v2 = z / u0;
  *tau = u0 / -beta;  // = 2 / (vᵀv) for v scaled to v0 = 1
  return true;
}

// One Francis double-shift step on the window [lo, hi] of the Hessenberg T,
// updating only the window (eigenvalues only). s, t: sum and product of the shifts.
void francis_step(Eigen::MatrixXd& T, int lo, int hi, double s, double t) {
  double x = T(lo, lo) * T(lo, lo) + T(lo, lo + 1) * T(lo + 1, lo) - s * T(lo, lo) + t;
  double y = T(lo + 1, lo) * (T(lo, lo) + T(lo + 1, lo + 1) - s);
  double z = T(lo + 1, lo) * T(lo + 2, lo + 1);
  for (int k = lo; k <= hi - 2; ++k) {
    double v1, v2, tau;
    if (reflector3(x, y, z, &v1, &v2, &tau)) {
      for (int j = std::max(lo, k - 1); j <= hi; ++j) {
        const double f = tau * (T(k, j) + v1 * T(k + 1, j) + v2 * T(k + 2, j));
        T(k, j) -= f;
        T(k + 1, j) -= f * v1;
        T(k + 2, j) -= f * v2;
      }
      if (k > lo) T(k + 1, k - 1) = T(k + 2, k - 1) = 0.0;
      const int last = std::min(k + 3, hi);
      for (int i = lo; i <= last; ++i) {
        const double f = tau * (T(i, k) + v1 * T(i, k + 1) + v2 * T(i, k + 2));
        T(i, k) -= f;
        T(i, k + 1) -= f * v1;
        T(i, k + 2) -= f * v2;
      }
    }
    x = T(k + 1, k);
    y = T(k + 2, k);
    if (k < hi - 2) z = T(k + 3, k);
  }
  // The last 2-vector (x, y) at rows hi-1, hi.
  const double alpha = std::hypot(x, y);
  if (alpha == 0.0) return;
  const double beta = -std::copysign(alpha, x), u0 = x - beta;
  const double v1 = y / u0, tau = u0 / -beta;
  for (int j = std::max(lo, hi - 2); j <= hi; ++j) {
    const double f = tau * (T(hi - 1, j) + v1 * T(hi, j));
    T(hi - 1, j) -= f;
    T(hi, j) -= f * v1;
  }
  if (hi - 2 >= lo) T(hi, hi - 2) = 0.0;
  for (int i = lo; i <= hi; ++i) {
    const double f = tau * (T(i, hi - 1) + v1 * T(i, hi));
    T(i, hi - 1) -= f;
    T(i, hi) -= f * v1;
  }
}

// Eigenvalues of the Hessenberg T (overwritten); false without convergence.
bool hessenberg_eigenvalues(Eigen::MatrixXd& T, double scale, Eigen::VectorXcd* w) {
  const int n = static_cast<int>(T.rows());
  w->resize(n);
  int hi = n - 1, iterations = 0, total = 0;
  while (hi >= 0) {
    int lo = hi;
    for (; lo > 0; --lo) {
      double s = std::abs(T(lo - 1, lo - 1)) + std::abs(T(lo, lo));
      if (s == 0.0) s = scale;
      if (std::abs(T(lo, lo - 1)) <= kEps * s) {
        T(lo, lo - 1) = 0.0;
        break;
      }
    }
    if (lo == hi) {
      (*w)(hi) = T(hi, hi);
      hi -= 1;
      iterations = 0;
      continue;
    }
    if (lo == hi - 1) {
      two_by_two(T(lo, lo), T(lo, hi), T(hi, lo), T(hi, hi), &(*w)(lo), &(*w)(hi));
      hi -= 2;
      iterations = 0;
      continue;
    }
    if (++total > 40 * n) return false;
    double s, t;
    if (++iterations % 10 == 0) {
      // Exceptional shifts break the rare cycles of the standard ones.
      const double e = std::abs(T(hi, hi - 1)) + std::abs(T(hi - 1, hi - 2));
      s = 2.0 * T(hi, hi) + 1.5 * e;
      t = (T(hi, hi) + 0.75 * e) * (T(hi, hi) + 0.75 * e) + 0.4375 * e * e;
    } else {
      const double a = T(hi - 1, hi - 1), b = T(hi - 1, hi), c = T(hi, hi - 1), d = T(hi, hi);
      s = a + d;
      t = a * d - b * c;
    }
    francis_step(T, lo, hi, s, t);
  }
  return w->allFinite();
}

// U⁻¹ b for the upper triangle U of A, the partial solution scaled down
// whenever an entry passes 1e150 (so that it stays finite).
template <class Matrix>
Eigen::VectorXd scaled_back_substitution(const Matrix& A, Eigen::VectorXd y) {
  const int n = static_cast<int>(y.size());
  for (int i = n - 1; i >= 0; --i) {
    y(i) = (y(i) - A.row(i).tail(n - i - 1).dot(y.tail(n - i - 1))) / A(i, i);
    if (std::abs(y(i)) > 1e150) y *= 1e-150;
  }
  return y;
}

}  // namespace

bool RealEigenpairs::compute(const Eigen::MatrixXd& M) {
  if (M.rows() != M.cols() || M.rows() == 0 || !M.allFinite()) return false;
  hessenberg_.compute(M);
  H_ = hessenberg_.matrixH();
  scale_ = H_.norm();
  Eigen::MatrixXd T = H_;
  return hessenberg_eigenvalues(T, scale_ > 0.0 ? scale_ : 1.0, &values_);
}

Eigen::VectorXd RealEigenpairs::eigenvector(double mu) const {
  const int n = static_cast<int>(H_.rows());
  // LU of H - mu I with partial pivoting between neighbouring rows (Hessenberg);
  // a zero pivot (mu exactly an eigenvalue) is replaced by a tiny one. Only the
  // Hessenberg part of each row is copied: the LU writes nothing below it.
  RowMatrix& A = lu_;
  A.resize(n, n);
  for (int i = 0; i < n; ++i) {
    const int from = std::max(0, i - 1);
    A.row(i).tail(n - from) = H_.row(i).tail(n - from);
  }
  A.diagonal().array() -= mu;
  const double tiny = kEps * (scale_ > 0.0 ? scale_ : 1.0);
  std::vector<char>& swapped = swapped_;
  swapped.assign(n, 0);
  for (int k = 0; k + 1 < n; ++k) {
    if (std::abs(A(k + 1, k)) > std::abs(A(k, k))) {
      A.row(k).tail(n - k).swap(A.row(k + 1).tail(n - k));
      swapped[k] = 1;
    }
    if (A(k, k) == 0.0) A(k, k) = tiny;
    const double m = A(k + 1, k) / A(k, k);
    A(k + 1, k) = m;
    A.row(k + 1).tail(n - k - 1) -= m * A.row(k).tail(n - k - 1);
  }
  if (A(n - 1, n - 1) == 0.0) A(n - 1, n - 1) = tiny;
  // Start from a vector with distinct entries (all ones can cancel exactly on
  // structured matrices); the second step removes what the first left of the
  // other eigenvectors (its residual is about n eps |H|, the second's ten
  // times less: tests/test_real_eigenpairs.py).
  Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(n, 1.0, 2.0);
  for (int step = 0; step < 2; ++step) {
    for (int k = 0; k + 1 < n; ++k) {
      if (swapped[k]) std::swap(y(k), y(k + 1));
      y(k + 1) -= A(k + 1, k) * y(k);
    }
    rhs_ = y;
    A.triangularView<Eigen::Upper>().solveInPlace(y);
    // A defective or exact eigenvalue can grow y past the range of doubles:
    // then again, rescaling as it grows.
    if (!y.allFinite()) y = scaled_back_substitution(A, rhs_);
    const double norm = y.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) break;
    y /= norm;
  }
  // Back to M's coordinates: y <- Q y, Q = H_0 ... H_{n-2}, H_k = I - tau_k v_k v_kᵀ
  // with v_k = (0, ..., 0, 1, essential_k) from row k + 1 (Eigen's packed storage).
  const Eigen::MatrixXd& packed = hessenberg_.packedMatrix();
  const Eigen::VectorXd& tau = hessenberg_.householderCoefficients();
  for (int k = n - 2; k >= 0; --k) {
    const int m = n - k - 2;
    const double s = tau(k) * (y(k + 1) + packed.col(k).tail(m).dot(y.tail(m)));
    y(k + 1) -= s;
    y.tail(m) -= s * packed.col(k).tail(m);
  }
  return y;
}

}  // namespace radialinit::poly
