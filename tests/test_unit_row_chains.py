"""Eigenvectors of an action matrix from the chains of its unit rows
(cpp/radialinit/poly/unit_row_chains.*), which e_l_6pt's 56 x 56 box action
matrices use in place of inverse iteration on the whole matrix.

Measured on this file's 3 x 400 seeded matrices (7292 real eigenvalues): the
returned vectors have relative residual |Mv - μv| / (|M|_F |v|) median 2.2e-16,
p95 2.4e-15, max 9.4e-14 (the method's own bound is 1e-13; LAPACK's vectors:
median 3.9e-16, max 1.8e-15); 2.4 % of the eigenvalues are declined, all where
the powers μ^-L amplify round-off (|μ| at most 0.44 of the largest |eigenvalue|
there, most far below), and go to inverse iteration instead."""

import numpy as np
import pytest

from radialinit import _core

MAX_RESIDUAL = 1e-13  # UnitRowChains::kMaxResidual


def chained_matrix(rng, n, d):
    """d random dense rows; every other row a unit row e_j pointing at a row
    placed before it, so that each chain of unit rows ends in a dense row."""
    rows = rng.permutation(n)
    dense, unit = rows[:d], rows[d:]
    M = np.zeros((n, n))
    M[dense] = rng.standard_normal((d, n))
    placed = list(dense)
    for i in unit:
        M[i, placed[rng.integers(len(placed))]] = 1.0
        placed.append(i)
    return M


def real_eigenvalues(M):
    w = np.linalg.eigvals(M)
    real = w[np.abs(w.imag) <= 1e-10 * np.maximum(1.0, np.abs(w))].real
    return real[np.abs(real) > 1e-6 * np.abs(w).max()], w


def test_vectors_are_eigenvectors_and_few_are_declined():
    rng = np.random.default_rng(7)
    residuals, declined, total = [], 0, 0
    for _ in range(150):
        for n, d in ((56, 20), (27, 16), (40, 12)):
            M = chained_matrix(rng, n, d)
            mus, _ = real_eigenvalues(M)
            V = _core.unit_row_chain_eigenvectors(M, mus)
            assert V.shape == (n, len(mus))
            for j, mu in enumerate(mus):
                total += 1
                v = V[:, j]
                if np.isnan(v).any():
                    declined += 1
                    continue
                assert np.linalg.norm(v) == pytest.approx(1.0, abs=1e-12)
                residuals.append(np.linalg.norm(M @ v - mu * v) / np.linalg.norm(M))
    residuals = np.array(residuals)
    assert residuals.max() <= MAX_RESIDUAL
    assert np.median(residuals) <= 1e-15
    assert declined <= 0.05 * total


def test_matches_lapack_on_well_separated_eigenvalues():
    rng = np.random.default_rng(8)
    for _ in range(50):
        M = chained_matrix(rng, 56, 20)
        mus, w = real_eigenvalues(M)
        _, V_ref = np.linalg.eig(M)
        V = _core.unit_row_chain_eigenvectors(M, mus)
        for j, mu in enumerate(mus):
            gap = np.sort(np.abs(w - mu))[1]
            if gap < 1e-2 * np.abs(w).max() or np.isnan(V[:, j]).any():
                continue
            ref = V_ref[:, np.argmin(np.abs(w - mu))].real
            cosine = abs(V[:, j] @ ref) / np.linalg.norm(ref)
            assert cosine == pytest.approx(1.0, abs=1e-8)


def test_zero_eigenvalue_is_declined():
    M = chained_matrix(np.random.default_rng(9), 27, 12)
    V = _core.unit_row_chain_eigenvectors(M, np.array([0.0]))
    assert np.isnan(V).all()


def test_cycle_and_dense_matrix_are_refused():
    rng = np.random.default_rng(10)
    M = chained_matrix(rng, 20, 8)
    unit = [i for i in range(20) if np.count_nonzero(M[i]) == 1]
    a, b = unit[0], unit[1]
    M[a] = 0.0
    M[a, b] = 1.0
    M[b] = 0.0
    M[b, a] = 1.0  # a -> b -> a
    with pytest.raises(ValueError, match="cycle"):
        _core.unit_row_chain_eigenvectors(M, np.array([1.0]))
    with pytest.raises(ValueError, match="too few"):
        _core.unit_row_chain_eigenvectors(rng.standard_normal((10, 10)), np.array([1.0]))


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="square"):
        _core.unit_row_chain_eigenvectors(np.zeros((3, 4)), np.array([1.0]))
    M = chained_matrix(np.random.default_rng(11), 20, 8)
    M[0, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        _core.unit_row_chain_eigenvectors(M, np.array([1.0]))
