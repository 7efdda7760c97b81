"""RANSAC's adaptive stopping count at low inlier ratios.

``required_iterations`` computed ``log(1 - p) / log(1 - w^k)``: for ``w^k``
below ~1e-16 the denominator rounds to 0 (w < 9.6% for k = 16, 4.4% for
k = 12, 1.6% for k = 9), the count is -inf and its cast to int undefined
(INT_MIN on x86), so the loop stopped at min_iterations with a contaminated
model, often reported as a success."""

import math

import numpy as np
import pytest

from radialinit import _core, estimate_two_view
from radialinit.solvers import SOLVERS
from radialinit.synthetic import make_two_view

SIZE = (1000, 1000)
P = 0.9999
INT_MAX = 2**31 - 1
RATIOS = np.geomspace(1e-3, 0.2, 60)


def _exact_count(w, k, p):
    """log(1 - p) / log(1 - w^k) in exact-enough float arithmetic (log1p)."""
    return math.log1p(-p) / math.log1p(-(w**k))


@pytest.mark.parametrize("k", range(6, 17))
@pytest.mark.parametrize("max_iterations", [10000, INT_MAX])
def test_low_ratio_count_is_max_or_large(k, max_iterations):
    counts = [_core.required_iterations(float(w), k, P, max_iterations) for w in RATIOS]
    for w, n in zip(RATIOS, counts):
        exact = _exact_count(w, k, P)
        assert 100 <= n <= max_iterations, (w, k, n)  # never below min_iterations, never negative
        if exact >= max_iterations:
            assert n == max_iterations, (w, k, n, exact)
        else:
            assert abs(n - math.ceil(exact)) <= 1, (w, k, n, exact)
    assert all(a >= b for a, b in zip(counts, counts[1:])), "not monotone in the inlier ratio"


@pytest.mark.parametrize("k", [6, 8, 9, 12, 16])
def test_count_over_the_whole_ratio_range(k):
    ratios = np.linspace(0.0, 1.0, 201)
    counts = [_core.required_iterations(float(w), k, P, 10000) for w in ratios]
    assert counts[0] == 10000 and counts[-1] == 0
    assert all(0 <= n <= 10000 for n in counts)
    assert all(a >= b for a, b in zip(counts, counts[1:]))
    for w, n in zip(ratios[1:-1], counts[1:-1]):
        assert abs(n - min(10000, math.ceil(_exact_count(w, k, P)))) <= 1, (w, k, n)


def test_count_edge_cases():
    assert _core.required_iterations(float("nan"), 8, P, 500) == 500
    assert _core.required_iterations(1e-300, 16, P, 500) == 500  # w^k underflows to 0
    assert _core.required_iterations(5e-20, 1, P, INT_MAX) == INT_MAX  # count overflows int
    assert _core.required_iterations(0.5, 8, 1.0 - 1e-16, INT_MAX) > 9000
    assert _core.required_iterations(0.9, 8, P, 10000) == math.ceil(_exact_count(0.9, 8, P))


def _true_inliers(p, threshold_px=1.0):
    """Correspondences within the threshold of the ground-truth model."""
    s = p.normalization.scale
    d = _core.epipolar_distances(p.F, p.lambda1_n, p.lambda2_n, p.x1_n, p.x2_n, s, s)
    return int(np.sum(d < threshold_px))


# (solver, model, matches, true-match ratio, seeds, options). The default case of
# the report (1000 matches, 20% mismatches, sigma = 1 px) for 16pt; fewer true
# matches or a lower min_iterations for the smaller samples, whose limits are
# lower; every case has seeds that stopped at min_iterations before the fix.
CASES = [
    ("f_l1l2_16pt", "f_l1l2", 1000, 0.8, range(6), {}),
    ("f_l1l2_12pt", "f_l1l2", 1000, 0.6, range(6), {}),
    ("f_l_9pt", "f_l", 3000, 0.5, range(8), dict(min_iterations=10)),
    ("f_l1l2_9pt", "f_l1l2", 3000, 0.7, range(6, 12), dict(max_iterations=200, min_iterations=3)),
]


@pytest.mark.parametrize("solver,model,num,ratio,seeds,kwargs", CASES, ids=[c[0] for c in CASES])
def test_low_inlier_ratio_does_not_stop_at_min_iterations(solver, model, num, ratio, seeds, kwargs):
    if solver not in SOLVERS:
        pytest.skip(f"solver {solver} is not built")
    min_iterations = kwargs.get("min_iterations", 100)
    bad = []
    for seed in seeds:
        p = make_two_view(num, inlier_ratio=ratio, lambda1=-0.2, lambda2=-0.3 if model == "f_l1l2" else None,
                          noise_px=1.0, seed=seed)
        truth = _true_inliers(p)
        res = estimate_two_view(p.x1_px, p.x2_px, SIZE, model=model, solver=solver, seed=seed, **kwargs)
        wrong = res.num_inliers < 0.5 * truth
        if (res.num_iterations == min_iterations and wrong) or (res.success and wrong):
            bad.append((seed, res.num_iterations, res.success, res.num_inliers, truth))
    assert not bad, f"(seed, iterations, success, inliers, true inliers): {bad}"
