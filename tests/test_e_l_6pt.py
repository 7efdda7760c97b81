"""e_l_6pt (seed §4.2): E + λ from 6 points. The checks and the instances are
in single_lambda_checks.py; measured values (noise-free, off-axis instances)
are in the comments. Its benchmark-only variants are checked in C++
(cpp/tests/test_variants.cpp, in CI's build with RADIALINIT_BENCHMARK_VARIANTS=ON)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import single_lambda_checks as checks

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
from templategen import template, zp  # noqa: E402
from templategen.problems import e_l_6pt as problem  # noqa: E402

CASE = checks.Case("e_l_6pt", median_max=-9, noise_max=0.2)


def test_noise_free_accuracy():
    # 2 x 1000 instances (seeds 11, 12): median -14.2, 0.4% / 0.8% above 1e-6;
    # E distance 99th percentile < 1e-12.
    checks.check_noise_free_accuracy(CASE)


@pytest.mark.parametrize("lam", [-0.3, 0.0])
def test_seed_lambda_and_zero(lam):
    # λ = 0 exactly: absolute error. Median -14.1 / -14.6, 0.5% / 1% above 1e-6.
    checks.check_fixed_lambda(CASE, lam)


def test_noise_one_pixel():
    # Median |Δλ| 0.07 at σ = 1 px, λ = -0.3 (the seed's Fig. 7 setting).
    checks.check_noise_one_pixel(CASE)


def test_closest_solution_is_essential():
    checks.check_closest_solution_constraints(CASE)


def test_contract_and_batch_agree():
    checks.check_contract_and_batch_agree(CASE)


@pytest.mark.parametrize("kind", checks.NEAR_DEGENERATE)
def test_near_degenerate_input_returns_finite(kind):
    checks.check_near_degenerate_finite(CASE.name, kind)


def test_quotient_dimension_is_52_over_zp():
    """The seed's 52 solutions: the grevlex staircase of a random instance over Z_p."""
    eqs = problem.equations(np.random.default_rng(3), zp.DEFAULT_PRIME)
    assert [e.degree for e in eqs] == [3, 5] + [6] * 6 + [5] * 3  # seed §4.2.1
    assert sum(1 for m in template.staircase(eqs, 9) if sum(m) <= 4) == 52


def test_short_baselines_keep_the_second_charts_stable_template():
    """E32 = 1 beside E33 = 1 solves on its 39 x 95 support box, but on the
    294 x 346 where a rotation alone nearly explains the sample
    (kShortBaseline in e_l_6pt.cpp). bench_degenerate.py's baseline sweep at
    these seeds, 600 each: baseline 5e-4 fails 44.2 % and pure rotations give
    no solution for 2.0 %; with the box always, 56.3 % and 6.3 %."""
    import bench_degenerate

    short = bench_degenerate.run_level("e_l_6pt", 6, 600, 1003, baseline=5e-4)
    rotation = bench_degenerate.run_level("e_l_6pt", 6, 600, 1005, baseline=0.0)
    assert short["fail"] <= 0.50, short
    assert rotation["none"] <= 0.04, rotation


def test_short_baselines_try_the_small_e32_template_before_the_large_one():
    """E32 = 1 alone without its support box (short baselines, or no Newton
    motion) solves on the 294 x 346 first, then on it in the other frame
    (E31 = 1), and on the 843 x 741 only where neither solve is clean
    (solve_first_clean in e_l_6pt.cpp). bench_degenerate.py, 600 instances,
    measured 2026-12-24: baseline 0.0005 fails 222 (37.0 %), the 843 x 741
    straight away 282 (47.0 %); baseline 0.005: 79 (13.2 %) against 88 (14.7 %)."""
    import bench_degenerate

    r = bench_degenerate.run_level("e_l_6pt", 6, 600, 8, baseline=0.0005)
    assert r["fail"] <= 0.40, r
    r = bench_degenerate.run_level("e_l_6pt", 6, 600, 7, baseline=0.005)
    assert r["fail"] <= 0.14, r


def test_support_boxes_fall_back_near_planes_and_short_baselines():
    """Each chart solves first on its 39 x 95 support box and falls back to its
    stable template where the box drops a root or misses the chart rule's
    Newton motion (solve_first_clean in e_l_6pt.cpp). bench_degenerate.py's
    levels at these seeds, 600 each, measured 2026-12-24: planar thickness 1e-4
    / 0 and baseline 0.05 fail 1.8 / 3.3 / 2.7 %; the boxes without the fallback
    6.0 / 7.5 / 6.8 %, the stable templates alone (session 12) 2.3 / 4.5 / 3.5 %."""
    import bench_degenerate

    levels = [("thickness", 1e-4, 4), ("thickness", 0.0, 5), ("baseline", 0.05, 1001)]
    for param, value, seed in levels:
        r = bench_degenerate.run_level("e_l_6pt", 6, 600, seed, **{param: value})
        assert r["fail"] <= 0.04, (param, value, r)
