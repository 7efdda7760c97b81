"""The Gröbner solvers over the λ range of real lenses (issue 13, item 2): at the
ends of λ_n ∈ [-2, 0.5] (F solvers) and at λ_c = -6 (E solver), on fisheye
geometry with points over the whole image disc (radialinit.synthetic.fisheye),
and the per-instance rescaling of the F solvers' coordinates
(cpp/radialinit/solvers/coordinate_scale.h). Measured rates are in the
comments; scripts/bench_lambda_range.py has the whole range."""

from __future__ import annotations

import numpy as np
import pytest

from radialinit import solvers, synthetic
from radialinit.synthetic.fisheye import fisheye_instances
from solver_metrics import closest_errors, quantiles

# (solver, λ of both images in its units). Failures (no solution within 1e-6)
# measured on 2000 instances (seed 1): f_l1l2_9pt 0.40% at -2, 0.35% at 0.5;
# f_l_8pt 0%, 0.15%; e_l_6pt 1.00% at -6 (0.48% where |E33| >= 0.01, the rest
# the chart E33 = 1, issue 13 item 1); medians -13.3 ... -14.8. The 200
# instances of seed 5 fail 0, 1, 0, 0, 0 times; the bound is 2 (99%).
ENDS = [("f_l1l2_9pt", -2.0), ("f_l1l2_9pt", 0.5), ("f_l_8pt", -2.0), ("f_l_8pt", 0.5), ("e_l_6pt", -6.0)]


@pytest.mark.parametrize("name,lam", ENDS)
def test_range_ends_recover_lambda(name, lam):
    spec = solvers.SOLVERS[name]
    x1s, x2s, truths = fisheye_instances(spec.num_points, 200, lambda1=lam, lambda2=None if spec.single_lambda else lam,
                                         calibrated=spec.essential, seed=5)
    err = closest_errors(*solvers.batch(name, x1s, x2s), truths, essential=spec.essential).log10_lambda
    assert np.mean(err > -6) <= 0.01, np.sort(err)[-5:]  # at least 99% of the 200 to 1e-6
    assert quantiles(err)["median"] <= -11


def rescaled_back(solution, rho: float):
    """A solution on x / ρ as a solution on x: λ = μ / ρ², F = D⁻¹ F' D⁻¹, D = diag(ρ, ρ, 1)."""
    d_inv = np.array([1 / rho, 1 / rho, 1.0])
    return synthetic.canonical(np.outer(d_inv, d_inv) * solution.M), solution.lambda1 / rho**2, solution.lambda2 / rho**2


@pytest.mark.parametrize("name", ["f_l1l2_9pt", "f_l_8pt"])
def test_rescaling_gives_the_solutions_of_the_unit_radius_problem(name):
    """Points already of RMS radius 1 are left (to rounding) as they are: their
    solutions, scaled back by the formula, are every solution of the original
    points, which the solver rescales itself."""
    spec = solvers.SOLVERS[name]
    x1s, x2s, _ = synthetic.minimal_instances(spec.num_points, 5, lambda1=-0.3, lambda2=None if spec.single_lambda
                                              else -0.2, seed=4)
    for x1, x2 in zip(x1s, x2s):
        direct = sorted(getattr(solvers, name)(x1, x2), key=lambda s: s.lambda1)
        rho = np.sqrt(np.mean(np.concatenate([x1, x2]) ** 2) * 2)
        via_unit = sorted((rescaled_back(s, rho) for s in getattr(solvers, name)(x1 / rho, x2 / rho)),
                          key=lambda s: s[1])
        assert len(direct) == len(via_unit) > 0
        for s, (M, l1, l2) in zip(direct, via_unit):
            assert abs(s.lambda1 - l1) <= 1e-8 * max(1.0, abs(l1)) and abs(s.lambda2 - l2) <= 1e-8 * max(1.0, abs(l2))
            assert min(np.linalg.norm(s.M - M), np.linalg.norm(s.M + M)) < 1e-8


@pytest.mark.parametrize("name", ["f_l1l2_9pt", "f_l_8pt"])
def test_solutions_follow_a_change_of_units(name):
    """x → c·x gives λ → λ / c² and F → D⁻¹ F D⁻¹ (D = diag(c, c, 1)) to the
    accuracy of the solve, for c far from 1 (pixel-sized and tiny coordinates)."""
    spec = solvers.SOLVERS[name]
    x1s, x2s, gts = synthetic.minimal_instances(spec.num_points, 50, lambda1=-0.3, seed=6)
    ref = closest_errors(*solvers.batch(name, x1s, x2s), gts).log10_lambda
    for c in (500.0, 1e-3):
        counts, mats, lams = solvers.batch(name, c * x1s, c * x2s)
        err = closest_errors(counts, mats, lams * c**2, gts).log10_lambda
        assert np.median(err) <= -11 and np.mean(err > -6) <= np.mean(ref > -6) + 0.02, (c, np.sort(err)[-3:])
