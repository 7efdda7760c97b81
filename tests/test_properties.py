"""Property tests (issue 7, item 3): every solver of the table and the two-view
estimator, on random and adversarial inputs (tests/adversarial.py: duplicate,
identical, all-zero, collinear and concentric points, huge and tiny
coordinates, planar scenes, pure rotation, λ = 0, tiny baseline, outliers),
give no crash and no hang, and only finite outputs or empty results.

Solvers also answer the same input twice bit-for-bit (a read of uninitialised
memory would show here) and keep the solution contract (count ≤
max_solutions, unit-Frobenius M, λ1 = λ2 for single-λ problems). Hypothesis
runs derandomized, so every run draws the same examples.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from adversarial import IMAGE_SIZE, SCALE, SCENE_KINDS, SOLVER_KINDS, scene_input, solver_input
from radialinit import estimate_two_view, solvers
from radialinit.two_view import MODELS

NAMES = list(solvers.SOLVERS)
SEEDS = st.integers(0, 2**32 - 1)


def fixed(max_examples: int):
    return settings(max_examples=max_examples, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])


def call(name, x1, x2):
    return getattr(solvers, name)(x1, x2)


def assert_solution_contract(name, sols):
    spec = solvers.SOLVERS[name]
    assert len(sols) <= spec.max_solutions
    for s in sols:
        assert s.M.shape == (3, 3)
        assert np.all(np.isfinite(s.M)) and np.isfinite(s.lambda1) and np.isfinite(s.lambda2), s
        assert np.linalg.norm(s.M) == pytest.approx(1.0, rel=1e-9), s
        largest = np.abs(s.M) >= (1 - 1e-12) * np.abs(s.M).max()  # ties: any of them may be the positive one
        assert s.M[largest].max() > 0, s
        if spec.single_lambda:
            assert s.lambda1 == s.lambda2


def as_tuples(sols):
    return [(s.M.tobytes(), s.lambda1, s.lambda2) for s in sols]


@pytest.mark.parametrize("name", NAMES)
@fixed(3 * len(SOLVER_KINDS))
@given(kind=st.sampled_from(list(SOLVER_KINDS)), seed=SEEDS)
def test_solver_on_adversarial_input(name, kind, seed):
    x1, x2 = solver_input(solvers.SOLVERS[name], kind, np.random.default_rng(seed))
    sols = call(name, x1, x2)
    assert_solution_contract(name, sols)
    assert as_tuples(call(name, x1.copy(), x2.copy())) == as_tuples(sols)


def any_finite_points(spec):
    counts = st.integers(spec.num_points, spec.num_points + (6 if spec.least_squares else 0))
    floats = st.floats(allow_nan=False, allow_infinity=False, allow_subnormal=True)
    return counts.flatmap(lambda n: st.tuples(arrays(np.float64, (n, 2), elements=floats),
                                              arrays(np.float64, (n, 2), elements=floats)))


@pytest.mark.parametrize("name", NAMES)
def test_solver_on_any_finite_doubles(name):
    """The whole double range, subnormals and ±1.8e308 included."""

    @fixed(25)
    @given(pair=any_finite_points(solvers.SOLVERS[name]))
    def run(pair):
        assert_solution_contract(name, call(name, *pair))

    run()


@pytest.mark.parametrize("name", NAMES)
def test_batch_on_adversarial_inputs(name):
    """One batch holding every adversarial kind agrees with the single calls:
    finite solutions in the first `count` slots, NaN after."""
    minimal = replace(solvers.SOLVERS[name], least_squares=False)  # one point count for the whole batch
    pairs = [solver_input(minimal, kind, np.random.default_rng(i)) for i, kind in enumerate(SOLVER_KINDS)]
    x1s, x2s = np.stack([p[0] for p in pairs]), np.stack([p[1] for p in pairs])
    counts, mats, lams = solvers.batch(name, x1s, x2s)
    for b, (x1, x2) in enumerate(pairs):
        single = call(name, x1, x2)
        assert counts[b] == len(single)
        assert np.all(np.isfinite(mats[b, : counts[b]])) and np.all(np.isfinite(lams[b, : counts[b]]))
        assert np.all(np.isnan(mats[b, counts[b]:])) and np.all(np.isnan(lams[b, counts[b]:]))


def model_of(spec) -> str | None:
    for model, (_, essential, single) in MODELS.items():
        if (essential, single) == (spec.essential, spec.single_lambda):
            return model
    return None


ESTIMATOR_SOLVERS = [n for n in NAMES if model_of(solvers.SOLVERS[n])]
DEFAULT_SOLVERS = [next(s for s in defaults if s in solvers.SOLVERS)
                   for defaults, _, _ in MODELS.values() if any(s in solvers.SOLVERS for s in defaults)]


def estimate(solver, x1, x2, **kwargs):
    spec = solvers.SOLVERS[solver]
    focal = {"focal1": SCALE} if spec.essential else {}
    return estimate_two_view(x1, x2, IMAGE_SIZE, model=model_of(spec), solver=solver, **focal, **kwargs)


def assert_result_is_sane(res, n):
    assert isinstance(res.success, bool)
    assert res.inlier_mask.shape == (n,) and res.inlier_mask.dtype == bool
    assert res.num_inliers == int(res.inlier_mask.sum())
    assert np.isfinite(res.runtime_s) and res.num_iterations >= 0
    if not res.success:
        assert res.F is None and res.num_inliers == 0
        return
    assert np.isfinite(res.lambda1) and np.isfinite(res.lambda2)
    for M in (res.F, res.E, res.R, res.t):
        assert M is None or np.all(np.isfinite(M))
    assert np.linalg.norm(res.F) == pytest.approx(1.0, rel=1e-9)


def scene_and_count(min_points):
    return st.tuples(st.sampled_from(list(SCENE_KINDS)), SEEDS, st.integers(min_points, 80))


@pytest.mark.parametrize("solver", ESTIMATOR_SOLVERS)
def test_ransac_on_adversarial_scenes(solver):
    spec = solvers.SOLVERS[solver]

    @fixed(6)
    @given(case=scene_and_count(max(spec.num_points, 8)))
    def run(case):
        kind, seed, n = case
        x1, x2 = scene_input(kind, n, np.random.default_rng(seed))
        res = estimate(solver, x1, x2, max_iterations=30, min_iterations=5, seed=seed % 1000)
        assert_result_is_sane(res, n)

    run()


@pytest.mark.parametrize("solver", DEFAULT_SOLVERS)
def test_kernel_voting_on_adversarial_scenes(solver):
    spec = solvers.SOLVERS[solver]

    @fixed(10)
    @given(case=scene_and_count(max(spec.num_points, 8)))
    def run(case):
        kind, seed, n = case
        x1, x2 = scene_input(kind, n, np.random.default_rng(seed))
        res = estimate(solver, x1, x2, method="kernel_voting", voting_samples=10, max_iterations=30,
                       min_iterations=5, seed=seed % 1000)
        assert_result_is_sane(res, n)
        if res.vote_density is not None:
            assert np.all(np.isfinite(res.vote_density)) and np.all(np.isfinite(res.vote_grid))

    run()


def worst_cases() -> None:
    """Every solver on every adversarial kind, and each model's default solver
    in an estimator run that finds nothing (every iteration is spent) on each
    scene kind. Run in a subprocess by the test below."""
    for name, spec in solvers.SOLVERS.items():
        for i, kind in enumerate(SOLVER_KINDS):
            assert_solution_contract(name, call(name, *solver_input(spec, kind, np.random.default_rng(i))))
    for solver in DEFAULT_SOLVERS:
        for i, kind in enumerate(SCENE_KINDS):
            x1, x2 = scene_input(kind, 40, np.random.default_rng(i))
            for method in ("ransac", "kernel_voting"):
                res = estimate(solver, x1, x2, method=method, max_iterations=50, min_iterations=50, seed=i)
                assert_result_is_sane(res, 40)


# The batch below takes a few seconds; under AddressSanitizer (scripts/sanitize.sh) 20x more.
HANG_SECONDS = 600 if "libasan" in os.environ.get("LD_PRELOAD", "") else 60


def test_worst_cases_return():
    """A hang detector, not a timing test: HANG_SECONDS means a call did not return."""
    code = f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); import test_properties as t; t.worst_cases()"
    try:
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=HANG_SECONDS)
    except subprocess.TimeoutExpired:
        pytest.fail(f"an adversarial solver or estimator call did not return within {HANG_SECONDS} s")
    assert proc.returncode == 0, proc.stderr[-3000:]
