"""The three linear-algebra solvers (issue 2, item 6): f_l1l2_16pt, f_l1l2_12pt, f_l_9pt.

Accuracy is judged as in the seed paper (§6.1.1): the returned solution closest
to ground truth (tests/solver_metrics.py). The λ error is relative, except for
a true λ of exactly 0, where it is absolute. Thresholds come from measured
distributions (printed in every failure message); the measured values, 600
noise-free instances per solver, are in the comments.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from radialinit import division, solvers, synthetic
from solver_metrics import closest_errors, quantiles

POINTS = {"f_l1l2_16pt": 16, "f_l1l2_12pt": 12, "f_l_9pt": 9}
PER_CASE = 150
RANDOM = (-0.8, 0.1)
# (lambda1, lambda2); the single-λ solver gets equal λ (lambda2 = None).
CASES_TWO = {"-0.2/-0.3": (-0.2, -0.3), "-0.01/-0.7": (-0.01, -0.7), "0/0": (0.0, 0.0), "random": (RANDOM, RANDOM)}
CASES_ONE = {"-0.2": (-0.2, None), "-0.7": (-0.7, None), "0": (0.0, None), "random": (RANDOM, None)}


def cases(name: str) -> dict:
    return CASES_ONE if solvers.SOLVERS[name].single_lambda else CASES_TWO


ALL_CASES = [(name, case) for name in POINTS for case in cases(name)]


@functools.cache
def solved(name: str, case: str, noise_px: float = 0.0, num_points: int | None = None, count: int = PER_CASE):
    """Seeded instances and the batch result, shared by the tests below."""
    l1, l2 = cases(name)[case]
    seed = 1000 * list(POINTS).index(name) + list(cases(name)).index(case) + int(100 * noise_px)
    x1s, x2s, gts = synthetic.minimal_instances(
        num_points or POINTS[name], count, lambda1=l1, lambda2=l2, noise_px=noise_px, seed=seed
    )
    return x1s, x2s, gts, solvers.batch(name, x1s, x2s)


def residual(x1, x2, M, lam1, lam2) -> float:
    """Largest |u2ᵀ M u1| / (|u1| |u2|) over the points."""
    u1, u2 = division.lift(x1, lam1), division.lift(x2, lam2)
    r = np.einsum("ni,ij,nj->n", u2, M, u1) / (np.linalg.norm(u1, axis=1) * np.linalg.norm(u2, axis=1))
    return float(np.abs(r).max())


@pytest.mark.parametrize("name,case", ALL_CASES)
def test_noise_free_closest_solution_is_exact(name, case):
    # Measured per case (150 instances): median log10 λ error -14.0 .. -11.8, 95th
    # percentile -13.2 .. -10.6; log10 F distance median -14.1 .. -13.7, 99th
    # percentile -12.6 .. -11.4. A D2 row paired with the wrong point (the known
    # f_l_9pt bug) gives median -0.01 here.
    _, _, gts, result = solved(name, case)
    err = closest_errors(*result, gts)
    lam = quantiles(err.log10_lambda)
    fdist = quantiles(np.log10(np.maximum(err.matrix, 1e-17)), (0.5, 0.95, 0.99))
    msg = f"{name} λ={case}: log10 λ error {lam}, log10 F distance {fdist}, counts {np.bincount(err.counts)}"
    assert lam["median"] <= -9 and lam["p95"] <= -6, msg
    assert fdist["p99"] <= -9, msg


@pytest.mark.parametrize("name", POINTS)
def test_solution_contract(name):
    spec = solvers.SOLVERS[name]
    for case in cases(name):
        _, _, _, (counts, mats, lams) = solved(name, case)
        assert counts.min() >= 1 and counts.max() <= spec.max_solutions
        for b, n in enumerate(counts):
            M, lam = mats[b, :n], lams[b, :n]
            assert np.all(np.isfinite(M)) and np.all(np.isfinite(lam))
            np.testing.assert_allclose(np.linalg.norm(M, axis=(1, 2)), 1.0, rtol=1e-12)
            largest = np.take_along_axis(M.reshape(n, 9), np.abs(M.reshape(n, 9)).argmax(1)[:, None], 1)
            assert np.all(largest > 0)
            if spec.single_lambda:
                assert np.array_equal(lam[:, 0], lam[:, 1])


def test_f_l1l2_16pt_is_rank_two_and_least_squares():
    _, _, _, (_, mats, _) = solved("f_l1l2_16pt", "random")
    assert np.linalg.svd(mats[:, 0], compute_uv=False)[:, 2].max() < 1e-14
    # More than 16 noise-free points: still exact.
    _, _, gts, result = solved("f_l1l2_16pt", "-0.01/-0.7", num_points=40, count=50)
    lam = quantiles(closest_errors(*result, gts).log10_lambda)
    assert lam["median"] <= -9 and lam["p95"] <= -6, lam


@pytest.mark.parametrize("name", ["f_l1l2_16pt", "f_l_9pt"])
def test_every_solution_satisfies_its_sample(name):
    # Exact formulations: every returned (F, λ) fits all sample points
    # (measured max residual 1e-12 for 16pt, 1e-14 for 9pt). Not so for the
    # 12-point GEP: its spurious eigenvectors are not of monomial form.
    x1s, x2s, _, (counts, mats, lams) = solved(name, "random")
    res = [residual(x1s[b], x2s[b], mats[b, k], *lams[b, k]) for b in range(len(counts)) for k in range(counts[b])]
    assert max(res) < 1e-10, quantiles(np.log10(res), (0.5, 0.95, 1.0))


@pytest.mark.parametrize("name", POINTS)
def test_swapping_the_images_transposes(name):
    """u2ᵀ F u1 = 0 ⇔ u1ᵀ Fᵀ u2 = 0: λ1 must belong to image 1 (the seed writes the transpose)."""
    case = "-0.7" if solvers.SOLVERS[name].single_lambda else "-0.01/-0.7"
    x1s, x2s, gts, _ = solved(name, case)
    counts, mats, lams = solvers.batch(name, x2s, x1s)
    for b in range(20):
        k = np.argmin(np.abs(lams[b, : counts[b], 0] - gts[b].lambda2_n))
        assert abs(lams[b, k, 1] - gts[b].lambda1_n) < 1e-8
        F = gts[b].F.T
        assert min(np.abs(mats[b, k] - F).max(), np.abs(mats[b, k] + F).max()) < 1e-8


@pytest.mark.parametrize("name", POINTS)
def test_noisy_minimal_sample(name):
    """σ = 1 px (1000 × 1000 image, the default protocol), λ = (-0.2, -0.3) or -0.2.

    Measured median max(|Δλ1|, |Δλ2|) of the closest solution, 300 instances:
    16pt 0.26, 12pt 0.34, 9pt 0.26 (quartiles about 0.13 and 0.5-0.9). One
    minimal sample with 1 px noise pins λ only to a few tenths in this
    geometry — the 9-point values agree with an independent scipy QEP solve to
    1e-8 — so the issue's 0.05 holds only with more points, in least squares
    (tests/test_least_squares_pencils.py); the bounds here are about 2× the
    measurements.
    """
    case = "-0.2" if solvers.SOLVERS[name].single_lambda else "-0.2/-0.3"
    _, _, gts, result = solved(name, case, noise_px=1.0, count=300)
    err = closest_errors(*result, gts)
    bound = {"f_l1l2_16pt": 0.5, "f_l1l2_12pt": 0.7, "f_l_9pt": 0.5}[name]
    q = quantiles(err.abs_lambda)
    assert q["median"] < bound, q
