#include "radialinit/poly/real_eigenpairs.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

namespace radialinit::poly {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// The largest growth of the entries (max |H| / max |M|) the elimination may
// have; past it, Householder reflectors reduce M instead. The action matrices
// of e_l_6pt's box grow by at most 2.3 (311 of them), random matrices by
// 1.6–4.5; Wilkinson's matrix for Gaussian elimination, by n - 1.
constexpr double kMaxGrowth = 10.0;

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

// Reduction of A to upper Hessenberg form H = Y A Y⁻¹ by stabilised
// elementary similarity transformations (Wilkinson, The Algebraic Eigenvalue
// Problem, §6.8; EISPACK's ELMHES): at column k, rows and columns k+1 and
// pivots[k] swap (the largest entry below the diagonal to k+1), then
// G = I - m e_{k+1}ᵀ with |m_i| <= 1 zeroes the column below the subdiagonal:
// A <- G A G⁻¹, rows i -= m_i row k+1, then column k+1 += A m. Half the
// arithmetic of Householder reflectors. On return A holds H on and above the
// subdiagonal and the multipliers m below it.
void elimination_hessenberg(Eigen::MatrixXd& A, std::vector<int>* pivots) {
  const int n = static_cast<int>(A.rows());
  double* const a = A.data();  // column-major
  pivots->assign(std::max(n - 2, 0), 0);
  for (int k = 0; k + 2 < n; ++k) {
    double* const ck = a + k * n;
    int p = k + 1;
    for (int i = k + 2; i < n; ++i)
      if (std::abs(ck[i]) > std::abs(ck[p])) p = i;
    (*pivots)[k] = p;
    if (ck[p] == 0.0) continue;  // the column is reduced already
    if (p != k + 1) {
      for (int j = k; j < n; ++j) std::swap(a[j * n + p], a[j * n + k + 1]);
      std::swap_ranges(a + p * n, a + (p + 1) * n, a + (k + 1) * n);
    }
    const double inv = 1.0 / ck[k + 1];
    bool any = false;
    for (int i = k + 2; i < n; ++i) {
      ck[i] *= inv;
      any = any || ck[i] != 0.0;
    }
    if (!any) continue;
    for (int j = k + 1; j < n; ++j) {
      double* const cj = a + j * n;
      const double r = cj[k + 1];
      for (int i = k + 2; i < n; ++i) cj[i] -= ck[i] * r;
    }
    // Column k+1 += A m over the nonzero multipliers, four columns a pass
    // (a short group padded with its first column, times 0).
    double* const c1 = a + (k + 1) * n;
    for (int i = k + 2; i < n;) {
      int col[4], count = 0;
      for (; i < n && count < 4; ++i)
        if (ck[i] != 0.0) col[count++] = i;
      if (count == 0) break;
      double m[4];
      for (int q = 0; q < 4; ++q) {
        m[q] = q < count ? ck[col[q]] : 0.0;
        if (q >= count) col[q] = col[0];
      }
      const double *x0 = a + col[0] * n, *x1 = a + col[1] * n, *x2 = a + col[2] * n, *x3 = a + col[3] * n;
      for (int r = 0; r < n; ++r) c1[r] += (m[0] * x0[r] + m[1] * x1[r]) + (m[2] * x2[r] + m[3] * x3[r]);
    }
  }
}

}  // namespace

bool RealEigenpairs::compute(const Eigen::MatrixXd& M) {
  if (M.rows() != M.cols() || M.rows() == 0 || !M.allFinite()) return false;
  Reduction& r = reduction_;
  r.packed = M;
  r.tau.resize(0);
  elimination_hessenberg(r.packed, &r.pivots);
  Eigen::MatrixXd T = r.packed.triangularView<Eigen::Upper>();
  if (T.rows() > 1) T.diagonal(-1) = r.packed.diagonal(-1);
  // The elimination's backward error grows with its growth of the entries:
  // past kMaxGrowth, Householder reflectors (backward stable) instead.
  if (!(T.cwiseAbs().maxCoeff() <= kMaxGrowth * M.cwiseAbs().maxCoeff())) {
    householder_.compute(M);
    r.packed = householder_.packedMatrix();
    r.tau = householder_.householderCoefficients();
    T = householder_.matrixH();
  }
  H_ = T;
  scale_ = H_.norm();
  return hessenberg_eigenvalues(T, scale_ > 0.0 ? scale_ : 1.0, &values_);
}

Eigen::VectorXd RealEigenpairs::eigenvector(double mu) const {
  Eigen::MatrixXd v;
  eigenvectors(&mu, 1, &v);
  return v.col(0);
}

namespace {

// Two doubles, SSE2's and NEON's width, as a GCC/Clang vector: arithmetic is
// element-wise, comparisons give masks, `mask ? a : b` selects by element.
using Pack = RealEigenpairs::Pack;
using PackMask = long long __attribute__((vector_size(16)));

Pack abs(Pack x) { return x < 0.0 ? -x : x; }

// Scales each lane of the n-vector y (P packs an entry) to unit 2-norm.
template <int P>
void normalize(Pack* y, int n) {
  for (int q = 0; q < P; ++q) {
    Pack norm2 = Pack{};
    for (int i = 0; i < n; ++i) norm2 += y[i * P + q] * y[i * P + q];
    Pack inv;
    for (int h = 0; h < 2; ++h) {
      const double norm = std::sqrt(norm2[h]);
      inv[h] = norm > 0.0 && std::isfinite(norm) ? 1.0 / norm : 1.0;
    }
    for (int i = 0; i < n; ++i) y[i * P + q] *= inv;
  }
}

// y <- Y⁻¹ y for the elimination's H = Y M Y⁻¹: Y⁻¹ = P_0 G_0⁻¹ ... P_{n-3}
// G_{n-3}⁻¹ (elimination_hessenberg), G_k⁻¹ = I + m_k e_{k+1}ᵀ.
template <int P>
void from_elimination(const Eigen::MatrixXd& packed, const std::vector<int>& pivots, Pack* y, int n) {
  for (int k = n - 3; k >= 0; --k) {
    const double* const m = packed.data() + k * n;  // column k below row k + 1
    for (int i = k + 2; i < n; ++i)
      for (int q = 0; q < P; ++q) y[i * P + q] += m[i] * y[(k + 1) * P + q];
    const int p = pivots[k];
    if (p != k + 1)
      for (int q = 0; q < P; ++q) std::swap(y[p * P + q], y[(k + 1) * P + q]);
  }
}

// y <- Q y for Householder's H = Qᵀ M Q: Q = H_0 ... H_{n-2}, H_k = I - tau_k
// v_k v_kᵀ with v_k = (0, ..., 0, 1, essential_k) from row k + 1 (Eigen's
// packed storage).
template <int P>
void from_householder(const Eigen::MatrixXd& packed, const Eigen::VectorXd& tau, Pack* y, int n) {
  for (int k = n - 2; k >= 0; --k) {
    const double* const v = packed.data() + k * n + k + 2;  // column k below row k + 1
    Pack s[P];
    for (int q = 0; q < P; ++q) s[q] = y[(k + 1) * P + q];
    for (int i = 0; i < n - k - 2; ++i)
      for (int q = 0; q < P; ++q) s[q] += v[i] * y[(k + 2 + i) * P + q];
    for (int q = 0; q < P; ++q) {
      s[q] *= tau(k);
      y[(k + 1) * P + q] -= s[q];
    }
    for (int i = 0; i < n - k - 2; ++i)
      for (int q = 0; q < P; ++q) y[(k + 2 + i) * P + q] -= s[q] * v[i];
  }
}

// Inverse iteration with the Hessenberg H for 2P eigenvalues at once, lane l
// (element l % 2 of pack l / 2 of each entry) holding mu[l]: the steps of one
// solve wait on each other (a division, then the next row), those of
// different eigenvalues do not, so that interleaved they keep the vector units
// busy. The unit eigenvectors, in M's coordinates, go to columns
// out[0 .. lanes) of V. `scratch`: reused storage.
template <int P>
void inverse_iteration(const RealEigenpairs::RowMatrix& H, const RealEigenpairs::Reduction& reduction, double scale, const double* mu_in, int lanes, double* out, std::vector<Pack>* scratch) {
  const int n = static_cast<int>(H.rows());
  const Pack tiny = Pack{} + kEps * scale;
  // U of H - mu I by rows, row k's entries k..n-1 from entry offset(k); the
  // row carried from step to step, y, and per step the multiplier and which
  // lanes swapped rows k and k + 1 (1, else 0).
  const auto offset = [n](int k) { return k * n - k * (k - 1) / 2; };
  const int u_size = offset(n);
  scratch->resize(static_cast<size_t>(P) * (u_size + 4 * n));
  Pack* const U = scratch->data();
  Pack* const cur = U + P * u_size;
  Pack* const y = cur + P * n;
  Pack* const mult = y + P * n;
  Pack* const swapped = mult + P * n;
  Pack mu[P];
  for (int l = 0; l < 2 * P; ++l) mu[l / 2][l % 2] = mu_in[std::min(l, lanes - 1)];  // padded with the last
  // LU with partial pivoting between neighbouring rows (H is Hessenberg): row
  // k + 1 enters fresh from H, row k is carried from the step before. A zero
  // pivot (mu exactly an eigenvalue) is replaced by a tiny one.
  for (int j = 0; j < n; ++j)
    for (int q = 0; q < P; ++q) cur[j * P + q] = H(0, j) - (j == 0 ? mu[q] : Pack{});
  for (int k = 0; k + 1 < n; ++k) {
    const double* const fresh = H.data() + (k + 1) * n;  // row-major
    Pack* const row = U + P * (offset(k) - k);            // row[j * P + q], j >= k
    PackMask s[P];
    Pack m[P];
    for (int q = 0; q < P; ++q) {
      const Pack a = cur[k * P + q], b = Pack{} + fresh[k];
      s[q] = abs(b) > abs(a);
      Pack pivot = s[q] ? b : a;
      pivot = pivot == 0.0 ? tiny : pivot;
      m[q] = (s[q] ? a : b) / pivot;
      row[k * P + q] = pivot;
      mult[k * P + q] = m[q];
      swapped[k * P + q] = s[q] ? Pack{} + 1.0 : Pack{};
    }
    for (int j = k + 1; j < n; ++j) {
      for (int q = 0; q < P; ++q) {
        const Pack f = fresh[j] - (j == k + 1 ? mu[q] : Pack{}), c = cur[j * P + q];
        row[j * P + q] = s[q] ? f : c;
        cur[j * P + q] = (s[q] ? c : f) - m[q] * row[j * P + q];
      }
    }
  }
  Pack* const last = U + P * offset(n - 1);
  for (int q = 0; q < P; ++q) last[q] = cur[(n - 1) * P + q] == 0.0 ? tiny : cur[(n - 1) * P + q];
  // Start from a vector with distinct entries (all ones can cancel exactly on
  // structured matrices); the second step removes what the first left of the
  // other eigenvectors (its residual is about n eps |H|, the second's ten
  // times less: tests/test_real_eigenpairs.py).
  for (int i = 0; i < n; ++i)
    for (int q = 0; q < P; ++q) y[i * P + q] = Pack{} + (n > 1 ? 1.0 + static_cast<double>(i) / (n - 1) : 1.0);
  for (int step = 0; step < 2; ++step) {
    for (int k = 0; k + 1 < n; ++k)
      for (int q = 0; q < P; ++q) {
        const PackMask s = swapped[k * P + q] != 0.0;
        const Pack a = y[k * P + q], b = y[(k + 1) * P + q];
        y[k * P + q] = s ? b : a;
        y[(k + 1) * P + q] = (s ? a : b) - mult[k * P + q] * y[k * P + q];
      }
    for (int i = n - 1; i >= 0; --i) {
      const Pack* const row = U + P * (offset(i) - i);
      Pack sum[P];
      for (int q = 0; q < P; ++q) sum[q] = y[i * P + q];
      for (int j = i + 1; j < n; ++j)
        for (int q = 0; q < P; ++q) sum[q] -= row[j * P + q] * y[j * P + q];
      for (int q = 0; q < P; ++q) {
        y[i * P + q] = sum[q] / row[i * P + q];
        // A defective or exact eigenvalue can grow y past the range of
        // doubles: such a lane is scaled down as it grows (the rest of its
        // right-hand side with it).
        const PackMask over = abs(y[i * P + q]) > 1e150;
        if (over[0] != 0 || over[1] != 0)
          for (int r = 0; r < n; ++r) y[r * P + q] = over ? y[r * P + q] * 1e-150 : y[r * P + q];
      }
    }
    normalize<P>(y, n);
  }
  if (reduction.tau.size() > 0)
    from_householder<P>(reduction.packed, reduction.tau, y, n);
  else
    from_elimination<P>(reduction.packed, reduction.pivots, y, n);
  normalize<P>(y, n);  // the elimination's Y is not orthogonal
  for (int l = 0; l < lanes; ++l)
    for (int i = 0; i < n; ++i) out[l * n + i] = y[i * P + l / 2][l % 2];
}

}  // namespace

void RealEigenpairs::eigenvectors(const double* mus, int count, Eigen::MatrixXd* V) const {
  const int n = static_cast<int>(H_.rows());
  V->resize(n, count);
  const double scale = scale_ > 0.0 ? scale_ : 1.0;
  // Eight lanes at a time (four packs: the fastest on 27 x 27 and 56 x 56
  // Hessenberg matrices), the last one to three on one pack.
  for (int c = 0; c < count;) {
    const int lanes = std::min(count - c, count - c > 3 ? 8 : 2);
    if (lanes > 2)
      inverse_iteration<4>(H_, reduction_, scale, mus + c, lanes, V->col(c).data(), &scratch_);
    else
      inverse_iteration<1>(H_, reduction_, scale, mus + c, lanes, V->col(c).data(), &scratch_);
    c += lanes;
  }
}

}  // namespace radialinit::poly
