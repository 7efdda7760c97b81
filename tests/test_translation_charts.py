"""The Gröbner solvers on the motions where their first chart M33 = 1 fails
(issue 13, item 1): a pure translation gives M = [t]×, M33 = 0, and a walking
camera moves forward with little rotation. Noise-free, seeded instances; the
true λ and M must come back to tight tolerance on at least 99 % of them.
The tolerances are about two orders of magnitude above the measured 99th
percentiles: f_l_8pt's in the comments below; f_l1l2_9pt over 1000 instances
(seeds 100-104, 2026-12-23, its chart rule with the F33 = 0 test) per motion,
log10 of the λ error median / p95 / p99 -12.8 / -11.0 / -10.0 (pure
translation) and -12.4 / -10.8 / -9.8 (forward), of the M distance -13.7 /
-12.2 / -11.3 and -13.9 / -12.6 / -11.6; 100.0 % and 99.7 % recovered
(2026-12-15, the rule before: 99.8 % and 99.9 %). Its chart F33 = 1 alone (f_l1l2_9pt_chart33)
recovers 0.4 % of the pure translations and 77 % of the forward motions.
e_l_6pt over the same 1000 (2026-12-15 18:31 UTC): λ error -13.4 / -12.0 /
-11.3 and -13.4 / -11.9 / -10.4, M distance -14.2 / -13.0 / -12.2 and
-14.1 / -13.0 / -12.0; 99.8 % and 99.6 % recovered (2026-12-23: 99.8 % and
99.5 %, one forward motion fewer; 2026-12-24, each chart on its support box
first: 99.8 % and 99.6 % again; session 14, E31 = 1 on its box first too:
99.9 % and 99.7 %; its chart
by a Newton motion from the translation fit; README, "e_l_6pt has a second
chart"). The forward instances it misses (4 of 1000; 3 in session 14) every chart and both
image orders miss alike. E33 = 1 alone (e_l_6pt_chart33) recovers none of
the pure translations and 47 % of the forward motions.
"""

from __future__ import annotations

import numpy as np
import pytest

from radialinit import solvers
from radialinit.division import distort
from radialinit.synthetic import rotation_matrix, skew
from solver_metrics import lambda_error, matrix_distance

COUNT = 200
# per solver: (λ error, M distance) tolerances
TOLERANCES = {"f_l_8pt": (1e-8, 1e-10), "f_l1l2_9pt": (1e-8, 1e-9), "e_l_6pt": (1e-8, 1e-10)}


def translating_pair(n: int, rng, forward: bool, single_lambda: bool):
    """``(x1, x2, M, λ1, λ2)`` (λ2 = λ1 if `single_lambda`): `n` points 2–4 units deep, normalized = calibrated
    coordinates (focal 1), so M = [t]× R serves F and E. Pure translation in a
    random direction, or forward motion: within 10–30° of the optical axis,
    rotated by at most 0.01 rad."""
    u = rng.uniform(-1.0, 1.0, size=(n, 2))
    X = np.column_stack([u, np.ones(n)]) * rng.uniform(2.0, 4.0, size=(n, 1))
    if forward:
        tilt, azimuth = np.radians(rng.uniform(10.0, 30.0)), rng.uniform(0.0, 2 * np.pi)
        t = np.array([np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), np.cos(tilt)])
        R = rotation_matrix(rng.normal(size=3), rng.uniform(0.0, 0.01))
    else:
        t, R = rng.normal(size=3), np.eye(3)
    t = 0.5 * t / np.linalg.norm(t)
    X2 = X @ R.T + t
    lam1, lam2 = rng.uniform(-0.8, 0.1, size=2)
    lam2 = lam1 if single_lambda else lam2
    return distort(X[:, :2] / X[:, 2:], lam1), distort(X2[:, :2] / X2[:, 2:], lam2), skew(t) @ R, lam1, lam2


def closest(name: str, forward: bool, seed: int) -> np.ndarray:
    """Per instance (rows): the λ error and the M distance of the solution
    closest in λ (inf without a solution)."""
    spec = solvers.SOLVERS[name]
    rng = np.random.default_rng(seed)
    out = np.full((COUNT, 2), np.inf)
    for b in range(COUNT):
        x1, x2, M, lam1, lam2 = translating_pair(spec.num_points, rng, forward, spec.single_lambda)
        sols = getattr(solvers, name)(x1, x2)
        if sols:
            s = min(sols, key=lambda s: lambda_error(s.lambda1, s.lambda2, lam1, lam2))
            out[b] = lambda_error(s.lambda1, s.lambda2, lam1, lam2), matrix_distance(s.M, M)
    return out


@pytest.mark.parametrize("forward", [False, True], ids=["pure_translation", "forward"])
@pytest.mark.parametrize("name", ["f_l_8pt", "f_l1l2_9pt", "e_l_6pt"])
def test_translation_recovers_truth(name, forward):
    err = closest(name, forward, seed=13)
    lambda_tol, matrix_tol = TOLERANCES[name]
    ok = (err[:, 0] < lambda_tol) & (err[:, 1] < matrix_tol)
    assert np.mean(ok) >= 0.99, f"{name}: {np.mean(~ok):.1%} of {COUNT} instances not recovered"


def test_e_l_6pt_forward_over_1000():
    """The 1000 forward motions of the docstring (seeds 100–104): e_l_6pt's
    chart rule recovers 99.6 % of them (2026-12-24; 99.5 % on 2026-12-23,
    99.6 % on 2026-12-15),
    the translation-fit rule before it 98.5 %."""
    err = np.vstack([closest("e_l_6pt", True, seed) for seed in range(100, 105)])
    lambda_tol, matrix_tol = TOLERANCES["e_l_6pt"]
    ok = (err[:, 0] < lambda_tol) & (err[:, 1] < matrix_tol)
    assert np.mean(ok) >= 0.99, f"e_l_6pt: {np.mean(~ok):.1%} of {len(ok)} forward motions not recovered"


@pytest.mark.parametrize("name", ["f_l1l2_9pt", "e_l_6pt"])
def test_solutions_of_two_charts_count_once(name):
    """Near a translation both charts solve (f_l1l2_9pt near a plane too);
    where both are regular they find the same roots, which must come back once,
    and never more than the problem's number of solutions."""
    spec = solvers.SOLVERS[name]
    rng = np.random.default_rng(21)
    for _ in range(60):
        x1, x2, *_ = translating_pair(spec.num_points, rng, True, spec.single_lambda)
        sols = getattr(solvers, name)(x1, x2)
        assert len(sols) <= spec.max_solutions
        for i, a in enumerate(sols):
            for b in sols[:i]:
                same = (abs(a.lambda1 - b.lambda1) <= 1e-8 * (1 + abs(b.lambda1))
                        and abs(a.lambda2 - b.lambda2) <= 1e-8 * (1 + abs(b.lambda2))
                        and np.linalg.norm(a.M - b.M) <= 1e-8)
                assert not same, f"{name} returned a solution twice (λ = {a.lambda1:.6g})"
