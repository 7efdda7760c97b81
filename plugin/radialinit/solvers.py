"""Typed re-exports of the C++ solvers.

Each solver takes ``x1, x2`` as (N, 2) float64 arrays — normalized
coordinates for the F solvers, calibrated coordinates for the E solver — and
returns a list of every real solution it finds, finite and unfiltered.

:data:`SOLVERS` is the table of this build. The default build has the public
solvers only; the benchmark-only variants (names ending in one of
:data:`BENCHMARK_VARIANT_SUFFIXES`: ``_std``, ``_small``, ``_chart33``, ...) are compiled in with the CMake option
``RADIALINIT_BENCHMARK_VARIANTS=ON`` (:data:`VARIANTS_BUILD_HINT`), and
:func:`require` fails with that hint when a script asks for one that is missing.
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

#: Name suffixes of the benchmark-only solver variants (the C++ registry's list).
BENCHMARK_VARIANT_SUFFIXES: tuple[str, ...] = tuple(_core.BENCHMARK_VARIANT_SUFFIXES)
#: Whether this build has them (CMake option RADIALINIT_BENCHMARK_VARIANTS).
BENCHMARK_VARIANTS_BUILT: bool = bool(getattr(_core, "BENCHMARK_VARIANTS", False))
#: How to build them.
VARIANTS_BUILD_HINT = (
    "the benchmark-only solver variants are built only with the CMake option RADIALINIT_BENCHMARK_VARIANTS=ON: "
    "pip install . -Ccmake.define.RADIALINIT_BENCHMARK_VARIANTS=ON, or in a CMake build dir "
    "cmake -DRADIALINIT_BENCHMARK_VARIANTS=ON <build dir> && cmake --build <build dir>"
)


def is_benchmark_variant(name: str) -> bool:
    """Whether `name` names a benchmark-only variant (built or not)."""
    return isinstance(name, str) and name.endswith(BENCHMARK_VARIANT_SUFFIXES)


def _unknown(names) -> str:
    what = f"unknown solver {names[0]!r}" if len(names) == 1 else f"unknown solvers {', '.join(map(repr, names))}"
    msg = f"{what} (not in this build); known: {', '.join(SOLVERS)}"
    if any(is_benchmark_variant(n) for n in names) and not BENCHMARK_VARIANTS_BUILT:
        msg += f"; {VARIANTS_BUILD_HINT}"
    return msg


def require(names) -> None:
    """Raise ValueError unless every solver of `names` is in this build; for a
    missing benchmark variant the message says how to build it."""
    names = list(names) if isinstance(names, (list, tuple, set, frozenset)) else [names]
    missing = [n for n in names if not (isinstance(n, str) and n in SOLVERS)]
    if missing:
        raise ValueError(_unknown(missing))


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
    require(name)
    return getattr(_core, name + "_batch")(x1s, x2s)


for _spec in SOLVERS.values():
    globals()[_spec.name] = _make(_spec)


def __getattr__(name: str):
    if is_benchmark_variant(name):
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}: {_unknown([name])}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["Solution", "SolverSpec", "SOLVERS", "BENCHMARK_VARIANT_SUFFIXES", "BENCHMARK_VARIANTS_BUILT",
           "VARIANTS_BUILD_HINT", "is_benchmark_variant", "require", "batch", *SOLVERS]
