"""The eigenvalue kernel of the Gröbner solvers (cpp/radialinit/poly/real_eigenpairs.*):
Hessenberg form by elimination (Householder where the elimination grows the
entries) + Francis double-shift QR for the eigenvalues, inverse iteration for
the eigenvectors of the real ones. Checked against numpy (LAPACK) on seeded
random matrices of the action-matrix sizes. Measured over 400 matrices per
kind and size (3, 16, 24, 27, 52, 56): eigenvalue mismatch to LAPACK p95
1.0-2.7e-14 (max 3.6e-13), relative eigenvector residual p95 1.1-1.9e-15
(max 2.3e-14); with Householder reflectors throughout (before session 21)
0.9-1.3e-14 (1.4e-13) and 0.9-1.7e-15 (4.9e-15). The bounds are 4-100x that."""

import numpy as np
import pytest

from radialinit import _core

SIZES = (3, 16, 24, 52)


def random_matrix(rng, n, kind):
    if kind == "general":
        return rng.standard_normal((n, n))
    if kind == "symmetric":
        A = rng.standard_normal((n, n))
        return A + A.T
    # diagonalisable with well-separated known real eigenvalues, like an action matrix
    P = rng.standard_normal((n, n)) + n * np.eye(n)
    return P @ np.diag(rng.uniform(-3, 3, n)) @ np.linalg.inv(P)


def eigenvalue_mismatch(ours, ref):
    """Largest distance from an eigenvalue of one set to the nearest of the other, relative to max(1, |λ|)."""
    d = np.abs(ours[:, None] - ref[None, :])
    scale = np.maximum(1.0, np.abs(ref))
    return max(np.max(d.min(axis=1) / np.maximum(1.0, np.abs(ours))), np.max(d.min(axis=0) / scale))


@pytest.mark.parametrize("kind", ["general", "symmetric", "diagonalisable"])
def test_matches_lapack_and_vectors_are_eigenvectors(kind):
    rng = np.random.default_rng({"general": 1, "symmetric": 2, "diagonalisable": 3}[kind])
    mismatch, residual = [], []
    for _ in range(100):
        for n in SIZES:
            M = random_matrix(rng, n, kind)
            w, real, V = _core.real_eigenpairs(M)
            assert w.shape == (n,)
            mismatch.append(eigenvalue_mismatch(w, np.linalg.eigvals(M)))
            assert V.shape == (n, real.size)
            if real.size:
                assert np.allclose(np.linalg.norm(V, axis=0), 1.0)
                residual.append(np.max(np.linalg.norm(M @ V - V * real, axis=0)) / np.linalg.norm(M))
    mismatch, residual = np.array(mismatch), np.array(residual)
    assert np.quantile(mismatch, 0.95) < 1e-12, np.quantile(mismatch, [0.5, 0.95, 1])
    assert np.quantile(residual, 0.95) < 1e-14, np.quantile(residual, [0.5, 0.95, 1])
    assert residual.max() < 1e-13


@pytest.mark.parametrize("n", [1, 2, 3, 8, 9, 10, 11, 12, 13, 14, 15, 27, 56])
def test_batched_eigenvectors_are_the_one_at_a_time_ones(n):
    """The batch runs eight lanes at a time (four to seven padded) and the last
    one to three on a two-lane kernel, each lane with its own pivoting: every
    count of real eigenvalues (n here; remainders 0-7 of eight) gives the
    vectors one at a time gives, to the bit, and each is an eigenvector."""
    rng = np.random.default_rng(100 + n)
    for _ in range(20):
        M = random_matrix(rng, n, "diagonalisable")
        _, real, V = _core.real_eigenpairs(M)
        _, real1, V1 = _core.real_eigenpairs(M, batched=False)
        assert np.array_equal(real, real1)
        assert np.array_equal(V, V1)
        if real.size:
            assert np.max(np.linalg.norm(M @ V - V * real, axis=0)) < 1e-13 * np.linalg.norm(M)


def test_symmetric_and_diagonalisable_spectra_are_all_real():
    rng = np.random.default_rng(4)
    for kind in ("symmetric", "diagonalisable"):
        for n in SIZES:
            w, real, _ = _core.real_eigenpairs(random_matrix(rng, n, kind))
            assert np.max(np.abs(w.imag)) < 1e-8 * max(1.0, np.max(np.abs(w)))
            assert real.size >= n - 2  # a close real pair may come out as a tiny complex pair


@pytest.mark.parametrize(
    "M, expected",
    [
        (np.array([[2.0]]), [2.0]),
        (np.array([[0.0, -1.0], [1.0, 0.0]]), [1j, -1j]),  # rotation: a complex pair only
        (np.zeros((4, 4)), [0.0] * 4),
        (np.eye(5), [1.0] * 5),
        (np.diag([1.0, 2.0, 3.0]) + np.diag([1.0, 1.0], 1), [1.0, 2.0, 3.0]),  # already triangular
        (np.array([[1.0, 1.0, 0.0], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]]), [1.0] * 3),  # Jordan block
    ],
)
def test_special_matrices(M, expected):
    w, real, V = _core.real_eigenpairs(M)
    assert np.allclose(np.sort_complex(w), np.sort_complex(np.array(expected, dtype=complex)), atol=1e-5)
    for mu, v in zip(real, V.T):
        assert np.linalg.norm(M @ v - mu * v) < 1e-5 * max(1.0, np.linalg.norm(M))


def check_against_lapack(M):
    w, real, V = _core.real_eigenpairs(M)
    assert eigenvalue_mismatch(w, np.linalg.eigvals(M)) < 1e-12
    assert real.size > 0
    assert np.allclose(np.linalg.norm(V, axis=0), 1.0)
    assert np.max(np.linalg.norm(M @ V - V * real, axis=0)) < 1e-13 * np.linalg.norm(M)


def test_elimination_swaps_rows_and_skips_reduced_columns():
    """A permuted block-triangular matrix: the elimination swaps the largest
    entry below the diagonal up, meets columns with nothing left to reduce
    (the zero block), and the eigenvectors go back through both."""
    rng = np.random.default_rng(6)
    n, m = 12, 5
    B = np.zeros((n, n))
    B[:m, :m] = random_matrix(rng, m, "diagonalisable")
    B[m:, m:] = random_matrix(rng, n - m, "diagonalisable")
    B[:m, m:] = rng.standard_normal((m, n - m))
    P = np.eye(n)[rng.permutation(n)]
    check_against_lapack(P @ B @ P.T)


def test_growing_elimination_falls_back_to_householder():
    """Wilkinson's matrix for Gaussian elimination (1 on the diagonal, -1
    below it, a last column of ones; 30 x 30, complex eigenvalues), coupled
    to four real ones: the elimination would grow the entries 29-fold, past
    the 10 it may (kMaxGrowth), so Householder reflectors reduce the matrix,
    and the vectors of the real eigenvalues go back through them."""
    n = 30
    M = np.zeros((n + 4, n + 4))
    M[:n, :n] = np.eye(n) - np.tril(np.ones((n, n)), -1)
    M[:n, n - 1] = 1.0
    M[n:, n:] = np.diag([0.2, 0.4, 0.6, 0.8])
    M[:n, n:] = np.random.default_rng(7).uniform(-1.0, 1.0, (n, 4))
    check_against_lapack(M)


def test_companion_matrix_roots():
    """Roots of a polynomial with known real roots (a companion matrix is Hessenberg already)."""
    roots = np.array([-3.0, -1.5, 0.25, 1.0, 2.0, 4.0])
    c = np.poly(roots)
    C = np.zeros((6, 6))
    C[0, :] = -c[1:]
    C[1:, :-1] = np.eye(5)
    _, real, _ = _core.real_eigenpairs(C)
    assert np.allclose(np.sort(real), roots, atol=1e-9)


@pytest.mark.parametrize("bad", [np.zeros((3, 4)), np.zeros((0, 0)), np.array([[np.nan, 0], [0, 1.0]]),
                                 np.array([[np.inf]])])
def test_bad_input_raises_value_error(bad):
    with pytest.raises(ValueError, match="M must"):
        _core.real_eigenpairs(bad)
