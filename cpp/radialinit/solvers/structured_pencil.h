// Real finite eigenpairs of a square pencil (A + lambda B) z = 0 whose B is zero
// outside K columns, as in the seed's §5 ("D2 has eight zero columns ... eight
// infinite eigenvalues") and in Fitzgibbon's linearised QEP.
//
// Split z = (z_Z, z_K) into the columns where B is zero and the K others:
//   A_Z z_Z + (A_K + lambda B_K) z_K = 0.
// With Q2 an orthonormal basis of the left null space of A_Z (A_Z = Q R, Q2 the
// last K columns of Q), z_K solves the K x K pencil
//   Q2^T (A_K + lambda B_K) z_K = 0,
// and z_Z = -A_Z^+ (A_K + lambda B_K) z_K. This removes the N - K infinite
// eigenvalues exactly. The small pencil goes to QZ, so neither A nor B needs to
// be invertible (a singular A is the noise-free lambda = 0 case).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <vector>

namespace radialinit {

template <int N>
struct PencilRoot {
  double lambda;
  Eigen::Matrix<double, N, 1> z;  // unit norm
};

template <int N, int K>
std::vector<PencilRoot<N>> structured_pencil_roots(const Eigen::Matrix<double, N, N>& A,
                                                   const Eigen::Matrix<double, N, N>& B,
                                                   const std::array<int, K>& b_columns) {
  constexpr int Z = N - K;
  std::array<bool, N> in_b{};
  for (int c : b_columns) in_b[c] = true;
  std::array<int, Z> zero_columns{};
  for (int c = 0, k = 0; c < N; ++c)
    if (!in_b[c]) zero_columns[k++] = c;

  Eigen::Matrix<double, N, Z> AZ;
  Eigen::Matrix<double, N, K> AK, BK;
  for (int k = 0; k < Z; ++k) AZ.col(k) = A.col(zero_columns[k]);
  for (int k = 0; k < K; ++k) AK.col(k) = A.col(b_columns[k]), BK.col(k) = B.col(b_columns[k]);

  std::vector<PencilRoot<N>> roots;
  const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, N, Z>> qr(AZ);
  if (qr.rank() < Z) return roots;  // degenerate data: z_Z is not determined
  const Eigen::Matrix<double, N, N> Q = qr.householderQ();
  const Eigen::Matrix<double, N, K> Q2 = Q.template rightCols<K>();
  const Eigen::Matrix<double, K, K> P = Q2.transpose() * AK, R = Q2.transpose() * BK;

  // P w = lambda (-R) w; a real eigenvalue comes from a 1x1 block of the real QZ form.
  const Eigen::GeneralizedEigenSolver<Eigen::Matrix<double, K, K>> qz(P, -R, true);
  if (qz.info() != Eigen::Success) return roots;
  for (int i = 0; i < K; ++i) {
    const double beta = qz.betas()(i);
    if (qz.alphas()(i).imag() != 0.0 || beta == 0.0) continue;
    const double lambda = qz.alphas()(i).real() / beta;
    if (!std::isfinite(lambda)) continue;
    const Eigen::Matrix<double, K, 1> w = qz.eigenvectors().col(i).real();
    Eigen::Matrix<double, N, 1> z;
    const Eigen::Matrix<double, Z, 1> zZ = -qr.solve((AK + lambda * BK) * w);
    for (int k = 0; k < Z; ++k) z(zero_columns[k]) = zZ(k);
    for (int k = 0; k < K; ++k) z(b_columns[k]) = w(k);
    const double n = z.norm();
    if (!(n > 0.0) || !z.allFinite()) continue;
    roots.push_back({lambda, z / n});
  }
  return roots;
}

}  // namespace radialinit
