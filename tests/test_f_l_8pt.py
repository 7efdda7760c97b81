"""f_l_8pt (Kukelova & Pajdla, CVPR 2007): F + λ with det F = 0 from 8 points.
The checks and the instances are in single_lambda_checks.py; measured values
(noise-free, off-axis instances) are in the comments. Its benchmark-only
variants are checked in C++ (cpp/tests/test_variants.cpp, in CI's build with
RADIALINIT_BENCHMARK_VARIANTS=ON)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import single_lambda_checks as checks

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
from templategen import template, zp  # noqa: E402
from templategen.problems import f_l_8pt as problem  # noqa: E402
from templategen.problems import f_l_8pt_f32 as chart_f32  # noqa: E402

CASE = checks.Case("f_l_8pt", median_max=-10, noise_max=0.4)


def test_noise_free_accuracy():
    # 2 x 1000 instances (seeds 11, 12): median -13.9, 0.7% / 0.3% above 1e-6;
    # F distance 99th percentile < 1e-11.
    checks.check_noise_free_accuracy(CASE)


@pytest.mark.parametrize("lam", [-0.3, 0.0])
def test_seed_lambda_and_zero(lam):
    # λ = 0 exactly: absolute error. Median -13.7 / -14.4, none above 1e-6.
    checks.check_fixed_lambda(CASE, lam)


def test_noise_one_pixel():
    # Median |Δλ| 0.16 at σ = 1 px, λ = -0.3.
    checks.check_noise_one_pixel(CASE)


def test_closest_solution_is_singular():
    checks.check_closest_solution_constraints(CASE)


def test_contract_and_batch_agree():
    checks.check_contract_and_batch_agree(CASE)


@pytest.mark.parametrize("kind", checks.NEAR_DEGENERATE)
def test_near_degenerate_input_returns_finite(kind):
    checks.check_near_degenerate_finite(CASE.name, kind)


def test_quotient_dimension_is_16_over_zp():
    """16 solutions: the grevlex staircase of a random instance over Z_p."""
    eqs = problem.equations(np.random.default_rng(3), zp.DEFAULT_PRIME)
    assert [e.degree for e in eqs] == [3, 3, 5]
    assert sum(1 for m in template.staircase(eqs, 8) if sum(m) <= 3) == 16



def test_chart_f32_has_the_same_16_solutions_over_zp():
    """The second chart F32 = 1 (templategen/problems/f_l_8pt_f32.py): 16
    standard monomials, all of degree <= 3, once the expansion reaches degree 10."""
    eqs = chart_f32.equations(np.random.default_rng(3), zp.DEFAULT_PRIME)
    assert [e.degree for e in eqs] == [4, 4, 7]
    assert sum(1 for m in template.staircase(eqs, 10) if sum(m) <= 3) == 16
