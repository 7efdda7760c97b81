"""Typed re-exports of the C++ solvers (names and contract: CONVENTIONS.md).

Each solver takes ``x1, x2`` as (N, 2) float64 arrays — normalized
coordinates for the F solvers, calibrated coordinates for the E solver — and
returns a list of every real solution it finds, finite and unfiltered.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from radialinit import _core
from radialinit._validate import as_point_pair


@dataclass(frozen=True)
class Solution:
    """``u2ᵀ M u1 = 0`` with ``u_i = (x, y, 1 + lambda_i r²)``. ``M`` is F or E
    (unit Frobenius norm, largest-magnitude entry positive)."""

    M: np.ndarray
    lambda1: float
    lambda2: float
    essential: bool

    @property
    def F(self) -> np.ndarray:
        if self.essential:
            raise AttributeError("an E + lambda solution has E, not F")
        return self.M

    @property
    def E(self) -> np.ndarray:
        if not self.essential:
            raise AttributeError("an F solution has F, not E")
        return self.M

    @property
    def lam(self) -> float:
        """The shared λ of single-λ problems."""
        return self.lambda1


@dataclass(frozen=True)
class SolverSpec:
    name: str
    num_points: int
    least_squares: bool
    max_solutions: int
    essential: bool
    single_lambda: bool


SOLVERS: dict[str, SolverSpec] = {row[0]: SolverSpec(*row) for row in _core.SOLVER_TABLE}


def _make(spec: SolverSpec):
    core = getattr(_core, spec.name)

    def solve(x1, x2) -> list[Solution]:
        x1, x2 = as_point_pair(x1, x2)
        return [Solution(M, l1, l2, spec.essential) for M, l1, l2 in core(x1, x2)]

    solve.__name__ = spec.name
    solve.__doc__ = core.__doc__
    return solve


def batch(name: str, x1s, x2s):
    """``(counts, matrices, lambdas)`` for many instances in one C++ call;
    x1s, x2s are (B, N, 2). Unused solution slots are NaN."""
    if name not in SOLVERS:
        raise ValueError(f"unknown solver {name!r}; known: {', '.join(SOLVERS)}")
    return getattr(_core, name + "_batch")(x1s, x2s)


for _spec in SOLVERS.values():
    globals()[_spec.name] = _make(_spec)

__all__ = ["Solution", "SolverSpec", "SOLVERS", "batch", *SOLVERS]
