"""f_l1l2_9pt (seed §4.1).

Instances: synthetic.minimal_instances (neither camera fixates the cube
centre, so F33 ≠ 0 and the seed's chart F33 = 1 holds the true solution).
Its benchmark-only variants _small and _std are not in the default build; CI
builds them (RADIALINIT_BENCHMARK_VARIANTS=ON) and checks them in C++
(cpp/tests/test_variants.cpp, the bounds these tests had).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from radialinit import solvers, synthetic
from solver_metrics import closest_errors, quantiles

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
from bench_degenerate import scene  # noqa: E402

def errors(name, x1s, x2s, gts):
    return closest_errors(*solvers.batch(name, x1s, x2s), gts)


@pytest.fixture(scope="module")
def wide_range():
    return synthetic.minimal_instances(9, 600, lambda1=(-0.8, 0.1), lambda2=(-0.8, 0.1), seed=1)


def test_noise_free_accuracy(wide_range):
    err = errors("f_l1l2_9pt", *wide_range)
    q = quantiles(err.log10_lambda)
    fail = np.mean(err.log10_lambda > -6)
    assert q["median"] <= -10, q
    assert fail < 0.01, fail
    assert np.median(err.matrix) < 1e-9


@pytest.mark.parametrize("lams", [(-0.2, -0.3), (-0.01, -0.7), (0.0, 0.0)])
def test_seed_lambda_pairs(lams):
    err = errors("f_l1l2_9pt", *synthetic.minimal_instances(9, 200, lambda1=lams[0], lambda2=lams[1], seed=2))
    assert quantiles(err.log10_lambda)["median"] <= -10
    assert np.mean(err.log10_lambda > -6) < 0.03


@pytest.mark.parametrize("noise_px, bound", [(0.1, 0.05), (1.0, 0.5)])
def test_noise(noise_px, bound):
    """Measured medians of |Δλ| (closest solution, λ = (-0.2, -0.3), 300
    instances): 0.038 at 0.1 px, 0.32 at 1 px (f_l1l2_12pt: 0.051, 0.40); the
    synthetic scene, not the solver, sets this sensitivity."""
    err = errors("f_l1l2_9pt", *synthetic.minimal_instances(9, 300, lambda1=-0.2, lambda2=-0.3, noise_px=noise_px,
                                                       seed=3))
    assert np.median(err.abs_lambda) < bound


# Near a plane the distortion-free estimate does not choose the chart, so both
# charts solve; at a pure rotation F33 = 1 alone fails. Failure rates measured
# over 10 seeds of 200 scenes (bench_degenerate.scene, seeds 100-109,
# 2026-12-15): thickness 0.001: 28.5-39.5 %, mean 35.4 % (the chart rule
# alone: 44-56.5 %, F33 = 1 alone: 34-45.5 %); baseline 0: 0.5-3 % (F33 = 1
# alone: 37-43.5 %).
@pytest.mark.parametrize("kwargs, bound", [({"thickness": 0.001}, 0.45), ({"baseline": 0.0}, 0.06)],
                         ids=["near_plane", "pure_rotation"])
def test_near_degenerate_scenes(kwargs, bound):
    rng = np.random.default_rng(7)
    data = [scene(9, rng, **kwargs) for _ in range(200)]
    x1s, x2s = np.array([d[0] for d in data]), np.array([d[1] for d in data])
    err = closest_errors(*solvers.batch("f_l1l2_9pt", x1s, x2s), [d[2] for d in data], essential=False)
    assert np.mean(err.log10_lambda > -6) <= bound


def test_contract_and_batch_agree(wide_range):
    x1s, x2s, _ = wide_range
    counts, mats, lams = solvers.batch("f_l1l2_9pt", x1s[:30], x2s[:30])
    assert np.all(counts <= 24)
    for b in range(30):
        sols = solvers.f_l1l2_9pt(x1s[b], x2s[b])
        assert len(sols) == counts[b]
        for k, s in enumerate(sols):
            assert np.isfinite(s.F).all() and np.isclose(np.linalg.norm(s.F), 1.0)
            assert s.F.flat[np.argmax(np.abs(s.F))] > 0
            assert np.allclose(s.F, mats[b, k]) and np.allclose([s.lambda1, s.lambda2], lams[b, k])


def test_degenerate_input_returns_finite():
    rng = np.random.default_rng(4)
    cases = [np.zeros((9, 2)), np.ones((9, 2)), np.repeat(rng.random((1, 2)), 9, axis=0),
             np.c_[np.linspace(-1, 1, 9), np.zeros(9)]]
    for x in cases:
        for s in solvers.f_l1l2_9pt(x, rng.random((9, 2))) + solvers.f_l1l2_9pt(x, x):
            assert np.isfinite(s.F).all() and np.isfinite([s.lambda1, s.lambda2]).all()


def test_second_chart_returns_only_solutions_of_the_sample():
    """Pure translations (F33 = 0) solve in F32 = 1, first on its 68 x 101
    support box, whose 33 eigenpairs hold 9 spurious ones: they must not come
    back. A returned (F, λ1, λ2) fits the sample when |u2ᵀ F u1| relative to
    the lifted points' norms and |det F| are below 1e-8 (the solver's check of
    a redundant template's roots, solution_set.h). Measured on these 100
    instances: 3 of 1082 returned solutions miss it, all three from the
    485 x 461 (whose roots are not checked) and the same with F32 = 1 on the
    485 x 461 alone (f_l1l2_9pt_stable_chart32, 3 of 1070). Unchecked, the
    box's real spurious roots (3.4 a solve on 300 generic instances) would be
    about a quarter of them. The true one is among them for every instance."""
    from radialinit.division import lift
    from test_translation_charts import translating_pair

    rng = np.random.default_rng(21)
    misfits, returned, found = 0, 0, 0
    for _ in range(100):
        x1, x2, M, lam1, lam2 = translating_pair(9, rng, False, False)
        sols = solvers.f_l1l2_9pt(x1, x2)
        for s in sols:
            u1, u2 = lift(x1, s.lambda1), lift(x2, s.lambda2)
            r = np.abs(np.einsum("ij,jk,ik->i", u2, s.F, u1))
            r /= np.linalg.norm(u1, axis=1) * np.linalg.norm(u2, axis=1)
            misfits += max(np.max(r), abs(np.linalg.det(s.F))) > 1e-8
        returned += len(sols)
        found += any(abs(s.lambda1 - lam1) < 1e-8 and abs(s.lambda2 - lam2) < 1e-8 for s in sols)
    assert misfits <= 0.01 * returned, (misfits, returned)
    assert found == 100
