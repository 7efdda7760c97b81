"""Accuracy measures for solver tests and benchmarks (shared by every solver test).

The seed paper (Kukelova et al. 2010, §6.1.2) judges a solver by the solution
*closest to ground truth*: a solver returns several real solutions and
choosing among them is the estimator's job, not the solver's.

Definitions used everywhere:

* **λ error** of one solution: ``max(e1, e2)`` with ``e_k = |λ_k - λ_k*| / |λ_k*|``
  (relative error), or ``|λ_k - λ_k*|`` (absolute error) when ``λ_k* == 0``.
* **log10 λ error**: ``log10`` of that, floored at ``FLOOR`` (1e-17, below
  double resolution) so exact hits stay finite; ``inf`` when an instance has
  no solution at all.
* **closest solution**: the solution with the smallest λ error.
* **F distance**: ``min(‖A - B‖, ‖A + B‖)`` of the unit-Frobenius matrices,
  i.e. equality up to scale and sign; ``inf`` without a solution.

Typical use with the batch entry point::

    from radialinit import solvers, synthetic
    from solver_metrics import closest_errors, quantiles

    x1s, x2s, gts = synthetic.minimal_instances(9, 500, lambda1=-0.2, lambda2=-0.3, seed=1)
    err = closest_errors(*solvers.batch("f_l1l2_9pt", x1s, x2s), gts)
    q = quantiles(err.log10_lambda)       # {'median': ..., 'p95': ...}

``gts`` are :class:`radialinit.synthetic.TwoViewProblem`; for an essential
solver pass ``essential=True`` (ground truth E and calibrated λ, the instances
made with ``calibrated=True``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FLOOR = 1e-17

__all__ = [
    "FLOOR",
    "ClosestErrors",
    "ground_truth",
    "lambda_error",
    "matrix_distance",
    "closest_errors",
    "quantiles",
]


def ground_truth(gt, essential: bool = False) -> tuple[np.ndarray, float, float]:
    """``(M, λ1, λ2)`` of a TwoViewProblem in the units the solver works in."""
    if essential:
        return gt.E, gt.lambda1_c, gt.lambda2_c
    return gt.F, gt.lambda1_n, gt.lambda2_n


def lambda_error(lam1, lam2, true1: float, true2: float) -> np.ndarray:
    """λ error (see module docstring) of arrays of estimates against one ground truth."""

    def one(est, true):
        d = np.abs(np.asarray(est, dtype=float) - true)
        return d / abs(true) if true != 0 else d

    return np.maximum(one(lam1, true1), one(lam2, true2))


def matrix_distance(M, M_true) -> np.ndarray:
    """Distance up to scale and sign; M is (3, 3) or (S, 3, 3)."""
    M = np.asarray(M, dtype=float)
    A = M / np.linalg.norm(M, axis=(-2, -1), keepdims=True)
    B = M_true / np.linalg.norm(M_true)
    return np.minimum(np.linalg.norm(A - B, axis=(-2, -1)), np.linalg.norm(A + B, axis=(-2, -1)))


@dataclass
class ClosestErrors:
    """Per instance, for its closest solution (inf where there is none)."""

    counts: np.ndarray        # number of real solutions returned
    log10_lambda: np.ndarray  # log10 λ error, floored at FLOOR
    abs_lambda: np.ndarray    # max(|Δλ1|, |Δλ2|), in the solver's units
    matrix: np.ndarray        # F (or E) distance up to scale and sign
    lambdas: np.ndarray       # (B, 2) the closest solution's (λ1, λ2), NaN where none


def closest_errors(counts, matrices, lambdas, gts, essential: bool = False) -> ClosestErrors:
    """Errors of the closest solution per instance, from a batch result
    ``(counts (B,), matrices (B, S, 3, 3), lambdas (B, S, 2))``."""
    B = len(counts)
    out = ClosestErrors(
        counts=np.asarray(counts).copy(),
        log10_lambda=np.full(B, np.inf),
        abs_lambda=np.full(B, np.inf),
        matrix=np.full(B, np.inf),
        lambdas=np.full((B, 2), np.nan),
    )
    for b in range(B):
        n = int(counts[b])
        if n == 0:
            continue
        M_true, t1, t2 = ground_truth(gts[b], essential)
        lam = lambdas[b, :n]
        err = lambda_error(lam[:, 0], lam[:, 1], t1, t2)
        k = int(np.argmin(err))
        out.log10_lambda[b] = np.log10(max(err[k], FLOOR))
        out.abs_lambda[b] = max(abs(lam[k, 0] - t1), abs(lam[k, 1] - t2))
        out.matrix[b] = matrix_distance(matrices[b, k], M_true)
        out.lambdas[b] = lam[k]
    return out


def quantiles(values, qs=(0.5, 0.95)) -> dict[str, float]:
    """``{'median': …, 'p95': …}`` (keys ``p<100q>`` besides the median);
    nearest-rank, so inf entries (instances without solutions) count as the
    worst values instead of turning the result into NaN."""
    v = np.asarray(values, dtype=float)
    out = {}
    for q in qs:
        key = "median" if q == 0.5 else f"p{100 * q:g}"
        out[key] = float(np.quantile(v, q, method="nearest"))
    return out
