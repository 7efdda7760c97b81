// Least-squares roots of an over-determined polynomial eigenvalue problem
//   A_Z z_Z + (C_0 + lambda C_1 + ... + lambda^D C_D) z_K ~ 0,   M rows > Z + K unknowns,
// the non-minimal use of Fitzgibbon's QEP (D = 2) and of the seed's §5 GEP (D = 1):
// the columns in z_Z do not carry lambda.
//
// The least-squares minimum over z_Z is the projection onto the left null space
// of A_Z (Q2^T, as in structured_pencil.h), which leaves an (M - Z) x K
// pencil; one QR of [Q2^T C_0 ... Q2^T C_D] compresses it to at most (D + 1) K
// rows T_i without changing any residual norm. lambda minimises the algebraic cost
//   c(lambda) = min_{|w| = 1} |sum_i lambda^i T_i w|^2 = mu_0(G(lambda)),
//   G(lambda) = sum_ij lambda^(i + j) T_i^T T_j   (the smallest eigenvalue mu_0).
// Starting points are the eigenvalues (real parts) of the square problem made of
// the first K rows, exact on noise-free data (not T_0^T (sum_i lambda^i T_i): when
// lambda = 0 fits exactly, T_0 is singular and that pencil is singular for every
// lambda). Newton's method on c polishes each one, with the derivatives of a
// simple eigenvalue
//   c' = w_0^T G' w_0,   c'' = w_0^T G'' w_0 + 2 sum_{j>0} (w_j^T G' w_0)^2 / (mu_0 - mu_j).
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace radialinit {

template <int N>
struct LeastSquaresRoot {
  double lambda;
  Eigen::Matrix<double, N, 1> z;  // (z_Z, z_K), unit norm
};

template <int Z, int K, int D>
class OverdeterminedPencil {
 public:
  using MatZ = Eigen::Matrix<double, Eigen::Dynamic, Z>;
  using MatK = Eigen::Matrix<double, Eigen::Dynamic, K>;
  using SquareK = Eigen::Matrix<double, K, K>;

  OverdeterminedPencil(const MatZ& AZ, const std::array<MatK, D + 1>& C) : C_(C), qr_(AZ) {
    if (qr_.rank() < Z) return;  // degenerate data: z_Z is not determined
    const Eigen::Index m = AZ.rows();
    Eigen::Matrix<double, Eigen::Dynamic, (D + 1) * K> S(m - Z, (D + 1) * K);
    for (int i = 0; i <= D; ++i) {
      MatK projected = C[i];
      projected.applyOnTheLeft(qr_.householderQ().transpose());
      S.middleCols(i * K, K) = projected.bottomRows(m - Z);
    }
    const Eigen::Index r = std::min<Eigen::Index>(m - Z, (D + 1) * K);
    const Eigen::HouseholderQR<decltype(S)> compress(S);
    const Eigen::Matrix<double, Eigen::Dynamic, (D + 1) * K> T =
        compress.matrixQR().topRows(r).template triangularView<Eigen::Upper>();
    for (int i = 0; i <= D; ++i)
      for (int j = 0; j <= D; ++j) G_[i + j] += T.middleCols(i * K, K).transpose() * T.middleCols(j * K, K);
    for (int i = 0; i <= D; ++i) start_[i] = T.block(0, i * K, K, K);
    valid_ = std::all_of(G_.begin(), G_.end(), [](const SquareK& g) { return g.allFinite(); });
  }

  // The distinct local minima of c reached from the starting points, lowest cost
  // first, at most max_roots of them, each with its z.
  std::vector<LeastSquaresRoot<Z + K>> roots(std::size_t max_roots) const {
    std::vector<LeastSquaresRoot<Z + K>> out;
    if (!valid_) return out;
    std::vector<std::pair<double, double>> found;  // (cost, lambda)
    for (double start : starting_points()) {
      double lambda = polish(start);
      if (!std::isfinite(lambda)) continue;
      const bool seen = std::any_of(found.begin(), found.end(), [&](const auto& f) {
        return std::abs(f.second - lambda) <= 1e-7 * (1.0 + std::abs(lambda));
      });
      if (!seen) found.emplace_back(cost(lambda), lambda);
    }
    std::sort(found.begin(), found.end());
    if (found.size() > max_roots) found.resize(max_roots);
    for (const auto& [unused, lambda] : found) {
      const Eigen::SelfAdjointEigenSolver<SquareK> eig(gram(lambda, 0));
      const Eigen::Matrix<double, K, 1> w = eig.eigenvectors().col(0);
      MatK CK = C_[D];
      for (int i = D - 1; i >= 0; --i) CK = lambda * CK + C_[i];
      Eigen::Matrix<double, Z + K, 1> z;
      z.template head<Z>() = -qr_.solve(CK * w);
      z.template tail<K>() = w;
      const double n = z.norm();
      if (!(n > 0.0) || !z.allFinite()) continue;
      out.push_back({lambda, z / n});
    }
    return out;
  }

 private:
  // |lambda| beyond this comes only from the numerically infinite eigenvalues of a
  // singular leading coefficient; no normalized or calibrated distortion is near it.
  static constexpr double kLambdaBound = 1e6;

  // The k-th derivative of G at lambda.
  SquareK gram(double lambda, int k) const {
    SquareK g = SquareK::Zero();
    for (int p = 2 * D; p >= k; --p) {
      double factor = 1.0;
      for (int q = 0; q < k; ++q) factor *= p - q;
      g = lambda * g + factor * G_[p];
    }
    return g;
  }

  double cost(double lambda) const {
    return Eigen::SelfAdjointEigenSolver<SquareK>(gram(lambda, 0), Eigen::EigenvaluesOnly).eigenvalues()(0);
  }

  std::vector<double> starting_points() const {
    // Companion form of sum_i lambda^i S_i, S_i the first K rows of T_i: y = (w, lambda w, ...),
    // A y = lambda B y.
    constexpr int L = D * K;
    Eigen::Matrix<double, L, L> A = Eigen::Matrix<double, L, L>::Zero(), B = Eigen::Matrix<double, L, L>::Identity();
    A.topRightCorner(L - K, L - K).setIdentity();
    for (int i = 0; i < D; ++i) A.block(L - K, i * K, K, K) = -start_[i];
    B.bottomRightCorner(K, K) = start_[D];
    std::vector<double> starts;
    const Eigen::GeneralizedEigenSolver<Eigen::Matrix<double, L, L>> qz(A, B, false);
    if (qz.info() != Eigen::Success) return starts;
    // A complex pair still marks a valley of c (noise moves real roots apart into
    // the complex plane): its real part is a starting point too.
    for (int i = 0; i < L; ++i) {
      if (qz.betas()(i) == 0.0) continue;
      const double lambda = qz.alphas()(i).real() / qz.betas()(i);
      if (std::abs(lambda) < kLambdaBound) starts.push_back(lambda);
    }
    return starts;
  }

  // Newton's method on c with backtracking; NaN when it leaves the bound.
  double polish(double lambda) const {
    for (int iteration = 0; iteration < 50; ++iteration) {
      const Eigen::SelfAdjointEigenSolver<SquareK> eig(gram(lambda, 0));
      const Eigen::Matrix<double, K, K>& W = eig.eigenvectors();
      const SquareK g1 = gram(lambda, 1);
      const Eigen::Matrix<double, K, 1> g1w = g1 * W.col(0);
      const double c = eig.eigenvalues()(0), d1 = W.col(0).dot(g1w);
      double d2 = W.col(0).dot(gram(lambda, 2) * W.col(0));
      for (int j = 1; j < K; ++j) {
        const double gap = c - eig.eigenvalues()(j);
        if (gap < 0.0) d2 += 2.0 * std::pow(W.col(j).dot(g1w), 2) / gap;
      }
      const double step = d2 > 0.0 ? -d1 / d2 : -std::copysign(0.1 * (1.0 + std::abs(lambda)), d1);
      if (std::abs(step) <= 1e-13 * (1.0 + std::abs(lambda))) return lambda + step;  // converged
      // Close to a minimum c is flat to rounding (a change of 1e-8 in lambda moves
      // it by about eps |G|), so small Newton steps are taken without comparing costs.
      if (d2 > 0.0 && std::abs(step) <= 1e-4 * (1.0 + std::abs(lambda))) {
        lambda += step;
        continue;
      }
      double t = 1.0;
      while (t > 1e-3 && !(cost(lambda + t * step) < c)) t *= 0.5;
      if (t <= 1e-3) break;  // no decrease left: a minimum to working precision
      lambda += t * step;
      if (!(std::abs(lambda) < kLambdaBound)) return NAN;
    }
    return lambda;
  }

  std::array<MatK, D + 1> C_;
  Eigen::ColPivHouseholderQR<MatZ> qr_;
  std::array<SquareK, 2 * D + 1> G_ = make_zero_grams();
  std::array<SquareK, D + 1> start_{};
  bool valid_ = false;

  static std::array<SquareK, 2 * D + 1> make_zero_grams() {
    std::array<SquareK, 2 * D + 1> g;
    for (auto& m : g) m.setZero();
    return g;
  }
};

}  // namespace radialinit
