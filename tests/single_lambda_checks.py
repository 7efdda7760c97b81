"""Checks shared by the single-λ minimal solver tests (test_e_l_6pt.py,
test_f_l_8pt.py): one :class:`Case` per solver, one function per check.

Instances come from synthetic.minimal_instances. With its default focal
length (the normalization scale) calibrated and normalized coordinates
coincide, so one set of instances serves the E and the F solvers.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from adversarial import scene
from radialinit import division, solvers, synthetic
from solver_metrics import closest_errors, quantiles


@dataclass(frozen=True)
class Case:
    name: str
    median_max: float   # bound on the median log10 λ error (issue 4)
    noise_max: float    # bound on the median |Δλ| at σ = 1 px, λ = -0.3

    @property
    def spec(self) -> solvers.SolverSpec:
        return solvers.SOLVERS[self.name]


def errors(name: str, x1s, x2s, gts):
    return closest_errors(*solvers.batch(name, x1s, x2s), gts, essential=solvers.SOLVERS[name].essential)


@functools.cache
def wide_range(num_points: int):
    return synthetic.minimal_instances(num_points, 1000, lambda1=(-0.8, 0.1), seed=11)


def check_noise_free_accuracy(case: Case):
    err = errors(case.name, *wide_range(case.spec.num_points))
    q = quantiles(err.log10_lambda)
    assert q["median"] <= case.median_max, q
    assert np.mean(err.log10_lambda > -6) < 0.01
    assert np.median(err.matrix) < 1e-12
    exact = err.log10_lambda < -8
    assert np.all(err.matrix[exact] < 1e-5), np.max(err.matrix[exact])


def check_fixed_lambda(case: Case, lam: float):
    err = errors(case.name, *synthetic.minimal_instances(case.spec.num_points, 200, lambda1=lam, seed=2))
    assert quantiles(err.log10_lambda)["median"] <= case.median_max
    assert np.mean(err.log10_lambda > -6) < 0.03


def check_noise_one_pixel(case: Case):
    x1s, x2s, gts = synthetic.minimal_instances(case.spec.num_points, 200, lambda1=-0.3, noise_px=1.0, seed=3)
    assert np.median(errors(case.name, x1s, x2s, gts).abs_lambda) < case.noise_max


def check_closest_solution_constraints(case: Case):
    """det M = 0 (and equal singular values for E), u2ᵀ M u1 = 0, λ1 = λ2."""
    x1s, x2s, gts = wide_range(case.spec.num_points)
    solve = getattr(solvers, case.name)
    for b in range(20):
        sols = solve(x1s[b], x2s[b])
        assert 0 < len(sols) <= case.spec.max_solutions
        s = min(sols, key=lambda s: abs(s.lam - gts[b].lambda1_n))
        assert s.lambda1 == s.lambda2
        sv = np.linalg.svd(s.M, compute_uv=False)
        assert sv[2] < 1e-10 and (not case.spec.essential or abs(sv[0] - sv[1]) < 1e-10)
        u1, u2 = division.lift(x1s[b], s.lam), division.lift(x2s[b], s.lam)
        assert np.abs(np.einsum("ni,ij,nj->n", u2, s.M, u1)).max() < 1e-10


def check_contract_and_batch_agree(case: Case):
    x1s, x2s, _ = wide_range(case.spec.num_points)
    counts, mats, lams = solvers.batch(case.name, x1s[:20], x2s[:20])
    for b in range(20):
        sols = getattr(solvers, case.name)(x1s[b], x2s[b])
        assert len(sols) == counts[b] <= case.spec.max_solutions
        for k, s in enumerate(sols):
            assert np.isclose(np.linalg.norm(s.M), 1.0) and s.M.flat[np.argmax(np.abs(s.M))] > 0
            assert np.allclose(s.M, mats[b, k]) and np.allclose([s.lambda1, s.lambda2], lams[b, k])


NEAR_DEGENERATE = {
    "planar": lambda n, rng: scene(n, rng, planar=True, lambdas=(-0.3, -0.3)),
    "tiny_baseline": lambda n, rng: scene(n, rng, baseline=1e-9, lambdas=(-0.3, -0.3)),
    "pure_rotation": lambda n, rng: scene(n, rng, baseline=0.0, lambdas=(-0.3, -0.3)),
    "lambda_zero": lambda n, rng: scene(n, rng, lambdas=(0.0, 0.0)),
    "near_centre": lambda n, rng: tuple(x * 1e-4 for x in scene(n, rng, lambdas=(-0.3, -0.3))),
}


def check_near_degenerate_finite(name: str, kind: str):
    spec = solvers.SOLVERS[name]
    rng = np.random.default_rng(5)
    x1s, x2s = map(np.array, zip(*[NEAR_DEGENERATE[kind](spec.num_points, rng) for _ in range(10)]))
    counts, mats, lams = solvers.batch(name, x1s, x2s)
    assert np.all(counts <= spec.max_solutions)
    for b, n in enumerate(counts):
        assert np.isfinite(mats[b, :n]).all() and np.isfinite(lams[b, :n]).all()

