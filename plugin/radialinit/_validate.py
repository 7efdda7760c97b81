"""Input checks shared by the public functions: each raises ValueError naming
the argument and the problem."""

from __future__ import annotations

import numbers

import numpy as np


def as_points(x, name: str, min_count: int = 0) -> np.ndarray:
    """A finite (N, 2) float64 array (copied from lists or non-contiguous input)."""
    if isinstance(x, np.ndarray) and np.iscomplexobj(x):
        raise ValueError(f"{name} must be real, got a complex array")
    try:
        a = np.array(x, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name} must be an (N, 2) array of numbers: {e}") from None
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"{name} must be an (N, 2) array of points, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = int(np.flatnonzero(~np.isfinite(a).all(axis=1))[0])
        raise ValueError(f"{name} contains a non-finite value (NaN or inf) in row {bad}")
    if len(a) < min_count:
        raise ValueError(f"{name} must have at least {min_count} points, got {len(a)}")
    return a


def as_point_pair(x1, x2, min_count: int = 0, names=("x1", "x2")) -> tuple[np.ndarray, np.ndarray]:
    a = as_points(x1, names[0], min_count)
    b = as_points(x2, names[1], min_count)
    if len(a) != len(b):
        raise ValueError(
            f"{names[0]} and {names[1]} must have the same number of points, got {len(a)} and {len(b)}"
        )
    return a, b


def check_positive(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    v = float(value)
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be positive and finite, got {value!r}")
    return v


def check_finite(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    v = float(value)
    if not np.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


FOCAL_RANGE_PX = (1e-3, 1e8)


def check_focal(value, name: str) -> float:
    """A focal length in pixels within FOCAL_RANGE_PX (beyond it the unit
    conversions over- or underflow)."""
    f = check_positive(value, name)
    lo, hi = FOCAL_RANGE_PX
    if not lo <= f <= hi:
        raise ValueError(f"{name} must be between {lo:g} and {hi:g} pixels, got {value!r}")
    return f


def check_point2(value, name: str) -> tuple[float, float]:
    try:
        a = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an (x, y) pair of numbers, got {value!r}") from None
    if a.shape != (2,):
        raise ValueError(f"{name} must be an (x, y) pair, got {value!r}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return float(a[0]), float(a[1])
