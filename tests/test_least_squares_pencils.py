"""f_l_9pt and f_l1l2_12pt on more points than their minimum: the least-squares
minimum of the algebraic error (cpp/radialinit/solvers/overdetermined_pencil.h),
and the issue's σ = 1 px bound for all three linear-algebra solvers.

The criterion, for a solver whose constraint matrix splits into columns Z that
do not carry λ and columns K that do: c(λ) = σ_min(Q2ᵀ D_K(λ))², Q2 an
orthonormal basis of the left null space of D_Z. The reference below evaluates
it with scipy's SVD on a grid and by bounded scalar minimisation, independent of
the C++ (Gram matrix, Newton's method on its smallest eigenvalue).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize

from radialinit import solvers, synthetic
from solver_metrics import closest_errors, quantiles

LEAST_SQUARES = ("f_l_9pt", "f_l1l2_12pt")
CASES = {"f_l_9pt": [(-0.3, None), (0.0, None), ((-0.8, 0.1), None)],
         "f_l1l2_12pt": [(-0.2, -0.3), (-0.01, -0.7), ((-0.8, 0.1), (-0.8, 0.1))]}


@functools.cache
def solved(name: str, case: int, num_points: int, noise_px: float = 0.0, count: int = 150):
    l1, l2 = CASES[name][case]
    seed = 7000 + 100 * LEAST_SQUARES.index(name) + 10 * case + num_points + int(10 * noise_px)
    x1s, x2s, gts = synthetic.minimal_instances(num_points, count, lambda1=l1, lambda2=l2,
                                                noise_px=noise_px, seed=seed)
    return x1s, x2s, gts, solvers.batch(name, x1s, x2s)


def split_columns(name: str, x1: np.ndarray, x2: np.ndarray):
    """(D_Z, [C_0, C_1, C_2]) with D_K(λ) = Σ λ^i C_i, in the solvers' column order."""
    u, v = x1.T
    p, q = x2.T
    r1, r2 = (x1**2).sum(1), (x2**2).sum(1)
    one, zero = np.ones_like(u), np.zeros_like(u)
    if name == "f_l_9pt":
        DZ = np.c_[p * u, p * v, q * u, q * v]
        C = [np.c_[p, q, u, v, one], np.c_[p * r1, q * r1, u * r2, v * r2, r1 + r2],
             np.c_[zero, zero, zero, zero, r1 * r2]]
    else:
        DZ = np.c_[p * u, p * v, p, q * u, q * v, q, p * r1, q * r1]
        C0 = np.c_[u, v, one, r1]
        C = [C0, r2[:, None] * C0, 0 * C0]
    return DZ, C


def algebraic_cost(name: str, x1, x2):
    DZ, C = split_columns(name, x1, x2)
    Q = scipy.linalg.qr(DZ, mode="full")[0]
    Q2 = Q[:, DZ.shape[1]:]
    P = [Q2.T @ c for c in C]
    return lambda lam: scipy.linalg.svdvals(P[0] + lam * P[1] + lam**2 * P[2])[-1] ** 2


@pytest.mark.parametrize("name", LEAST_SQUARES)
@pytest.mark.parametrize("case", [0, 1, 2])
@pytest.mark.parametrize("extra", [1, 31])
def test_noise_free_least_squares_is_exact(name, case, extra):
    # Measured (1000 instances per case and point count): median log10 λ error
    # -14.2 .. -11.3, 95th percentile -13.4 .. -9.6, 99th -13.0 .. -8.6, none
    # above 1e-6; log10 F distance 99th percentile -13.2 .. -10.5.
    n = solvers.SOLVERS[name].num_points + extra
    _, _, gts, result = solved(name, case, n)
    err = closest_errors(*result, gts)
    lam = quantiles(err.log10_lambda)
    fdist = quantiles(np.log10(np.maximum(err.matrix, 1e-17)), (0.5, 0.99))
    assert lam["median"] <= -9 and lam["p95"] <= -6, (lam, fdist)
    assert fdist["p99"] <= -7, (lam, fdist)


@pytest.mark.parametrize("name", LEAST_SQUARES)
def test_roots_are_minima_of_the_algebraic_cost(name):
    """Every returned λ is a local minimum of c (scipy agrees to 1e-6), and the
    global minimum of c over λ ∈ [-1.5, 1] is among them."""
    x1s, x2s, gts, (counts, _, lams) = solved(name, 2, 40, noise_px=1.0, count=40)
    grid = np.linspace(-1.5, 1.0, 501)
    for b in range(len(counts)):
        cost = algebraic_cost(name, x1s[b], x2s[b])
        roots = lams[b, : counts[b], 1]
        assert len(roots) >= 1
        for lam in roots:
            ref = scipy.optimize.minimize_scalar(cost, bounds=(lam - 0.02, lam + 0.02), method="bounded",
                                                 options={"xatol": 1e-12})
            assert abs(ref.x - lam) < 1e-6, (b, lam, ref.x)
        values = np.array([cost(g) for g in grid])
        k = int(values.argmin())
        if 0 < k < len(grid) - 1:
            best = scipy.optimize.minimize_scalar(cost, bounds=(grid[k - 1], grid[k + 1]), method="bounded",
                                                  options={"xatol": 1e-12}).x
            assert np.min(np.abs(roots - best)) < 1e-6, (b, best, roots)


@pytest.mark.parametrize("name", LEAST_SQUARES)
def test_point_order_does_not_matter(name):
    x1s, x2s, _, (counts, mats, lams) = solved(name, 0, 30, noise_px=1.0, count=20)
    rng = np.random.default_rng(3)
    for b in range(len(counts)):
        order = rng.permutation(30)
        c, M, L = solvers.batch(name, x1s[b : b + 1, order], x2s[b : b + 1, order])
        assert c[0] == counts[b]
        i, j = np.argsort(lams[b, : counts[b], 1]), np.argsort(L[0, : c[0], 1])
        np.testing.assert_allclose(L[0, j], lams[b, i], atol=1e-9)
        np.testing.assert_allclose(M[0, j], mats[b, i], atol=1e-7)


@pytest.mark.parametrize("name,case", [("f_l_9pt", 0), ("f_l1l2_12pt", 0), ("f_l1l2_16pt", None)])
def test_noisy_least_squares_meets_the_issue_bound(name, case):
    """σ = 1 px, 100 points of the default protocol: median |Δλ| (the larger of
    the two) of the closest solution below the issue's 0.05. Measured (1000
    instances): f_l_9pt 0.0065 (95th percentile 0.021), f_l1l2_12pt 0.012
    (0.043), f_l1l2_16pt 0.014 (0.050); with 30 points 0.017 / 0.034 / 0.060,
    from a minimal sample 0.16 / 0.45 / 0.42 (scripts/bench_solvers.py)."""
    if case is None:
        x1s, x2s, gts = synthetic.minimal_instances(100, 200, lambda1=-0.2, lambda2=-0.3, noise_px=1.0, seed=77)
        result = solvers.batch(name, x1s, x2s)
    else:
        _, _, gts, result = solved(name, case, 100, noise_px=1.0, count=200)
    q = quantiles(closest_errors(*result, gts).abs_lambda)
    assert q["median"] < 0.05, q


@pytest.mark.parametrize("name", LEAST_SQUARES)
def test_degenerate_least_squares_input_returns_nothing(name):
    n = solvers.SOLVERS[name].num_points + 5
    same = np.tile([[0.25, -0.5]], (n, 1))
    assert solvers.batch(name, same[None], same[None])[0][0] == 0
    line = np.c_[np.linspace(-0.5, 0.5, n), np.zeros(n)]
    for sol in getattr(solvers, name)(line, line):
        assert np.all(np.isfinite(sol.M)) and np.isfinite(sol.lambda1)
