"""Random and adversarial inputs for the solvers and the two-view estimator,
shared by tests/test_properties.py and scripts/fuzz_solvers.py.

Every generator is a pure function of a ``numpy.random.Generator``, so an
input is reproduced from ``(kind, seed)`` alone::

    x1, x2 = solver_input(SOLVERS["f_l1l2_9pt"], "planar", np.random.default_rng(7))
    x1_px, x2_px = scene_input("pure_rotation", 60, np.random.default_rng(7))

Scenes: camera 1 at the origin looking along +z, focal 1
in normalized (= calibrated) units, division distortion with λ ≤ 0 (so every
point has a distorted image), ``x2 ~ R x1 + t``.
"""

from __future__ import annotations

import numpy as np

from radialinit.division import distort
from radialinit.synthetic import rotation_matrix

# Estimator inputs are in pixels of an image of this size (principal point at the centre).
IMAGE_SIZE = (640, 480)
SCALE = max(IMAGE_SIZE) / 2.0
CENTRE = np.array(IMAGE_SIZE, dtype=float) / 2.0


def _unit(rng) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def scene(n: int, rng, *, planar=False, baseline=0.5, lambdas=None, noise=0.0):
    """``(x1, x2)`` distorted normalized coordinates of `n` points seen by two
    cameras `baseline` apart (0: pure rotation). ``lambdas`` defaults to a random
    ``(λ1, λ2)`` in [-0.8, 0]."""
    u = rng.uniform(-1.0, 1.0, size=(n, 2))
    if planar:
        a, b = rng.uniform(-0.4, 0.4, size=2)
        X = np.column_stack([u, 3.0 + a * u[:, 0] + b * u[:, 1]])
    else:
        X = np.column_stack([u, rng.uniform(2.0, 4.0, size=n)])
    R = rotation_matrix(_unit(rng), rng.uniform(0.0, 0.3))
    X2 = X @ R.T + baseline * _unit(rng)
    lam1, lam2 = rng.uniform(-0.8, 0.0, size=2) if lambdas is None else lambdas
    x1 = distort(X[:, :2] / X[:, 2:], lam1)
    x2 = distort(X2[:, :2] / X2[:, 2:], lam2)
    if noise:
        x1, x2 = x1 + rng.normal(scale=noise, size=x1.shape), x2 + rng.normal(scale=noise, size=x2.shape)
    return x1, x2


def _with_duplicates(n, rng):
    x1, x2 = scene(n, rng)
    src = rng.integers(0, n, size=max(1, n // 3))
    dst = rng.integers(0, n, size=len(src))
    x1[dst], x2[dst] = x1[src], x2[src]
    return x1, x2


def _on_line(n, rng):
    t = rng.uniform(-1.0, 1.0, size=(n, 1))
    return (rng.normal(size=2) * 0.3 + t * _unit(rng)[:2], rng.normal(size=2) * 0.3 + t * _unit(rng)[:2])


def _on_circle(n, rng):
    """Every point at the same radius from the distortion centre: λ only
    rescales the lifted points, so it is unobservable."""
    a1, a2 = rng.uniform(0, 2 * np.pi, size=(2, n))
    r1, r2 = rng.uniform(0.05, 1.0, size=2)
    return (r1 * np.column_stack([np.cos(a1), np.sin(a1)]), r2 * np.column_stack([np.cos(a2), np.sin(a2)]))


def _scaled(factor):
    def make(n, rng):
        x1, x2 = scene(n, rng)
        return x1 * factor, x2 * factor

    return make


def _extreme_scale(n, rng):
    x1, x2 = scene(n, rng)
    return x1 * 10.0 ** rng.uniform(-300, 300), x2 * 10.0 ** rng.uniform(-300, 300)


def _mixed_magnitude(n, rng):
    x1, x2 = scene(n, rng)
    big, small = rng.integers(0, n, size=2)
    x1[big] *= 1e8
    x2[small] *= 1e-8
    return x1, x2


def _mismatched(n, rng):
    x1, x2 = scene(n, rng)
    return x1, x2[rng.permutation(n)]


def _on_axes(n, rng):
    """Coordinates with exact zeros (points on the image axes)."""
    x1, x2 = scene(n, rng)
    x1[::2, 0] = 0.0
    x2[1::2, 1] = 0.0
    return x1, x2


# kind -> generator(n, rng) of (x1, x2) in solver units (normalized or calibrated).
SOLVER_KINDS = {
    "uniform": lambda n, rng: (rng.uniform(-1, 1, (n, 2)), rng.uniform(-1, 1, (n, 2))),
    "wide_gaussian": lambda n, rng: tuple(rng.normal(size=(2, n, 2)) * 10.0 ** rng.uniform(-12, 8)),
    "scene": lambda n, rng: scene(n, rng),
    "scene_noisy": lambda n, rng: scene(n, rng, noise=1e-3),
    "lambda_zero": lambda n, rng: scene(n, rng, lambdas=(0.0, 0.0)),
    "planar": lambda n, rng: scene(n, rng, planar=True),
    "pure_rotation": lambda n, rng: scene(n, rng, baseline=0.0),
    "tiny_baseline": lambda n, rng: scene(n, rng, baseline=1e-9),
    "near_centre": _scaled(1e-4),
    "huge": _scaled(1e8),
    "tiny": _scaled(1e-12),
    "extreme_scale": _extreme_scale,
    "mixed_magnitude": _mixed_magnitude,
    "duplicates": _with_duplicates,
    "identical": lambda n, rng: (np.tile(rng.normal(size=2), (n, 1)), np.tile(rng.normal(size=2), (n, 1))),
    "zeros": lambda n, rng: (np.zeros((n, 2)), np.zeros((n, 2))),
    "collinear": _on_line,
    "circle": _on_circle,
    "same_points": lambda n, rng: (lambda x: (x, x.copy()))(scene(n, rng)[0]),
    "mismatched": _mismatched,
    "integer_grid": lambda n, rng: tuple(rng.integers(-3, 4, size=(2, n, 2)).astype(float)),
    "on_axes": _on_axes,
}


def solver_input(spec, kind: str, rng) -> tuple[np.ndarray, np.ndarray]:
    """An input of `kind` for the solver described by `spec` (a
    ``radialinit.solvers.SolverSpec``): its point count, or up to 8 more for a
    least-squares solver."""
    n = spec.num_points + (int(rng.integers(0, 9)) if spec.least_squares else 0)
    x1, x2 = SOLVER_KINDS[kind](n, rng)
    return np.ascontiguousarray(x1, dtype=float), np.ascontiguousarray(x2, dtype=float)


def _to_px(x1, x2):
    return x1 * SCALE + CENTRE, x2 * SCALE + CENTRE


def _with_outliers(fraction):
    def make(n, rng):
        x1, x2 = _to_px(*scene(n, rng, noise=0.5 / SCALE))
        bad = rng.random(n) < fraction
        x2[bad] = rng.random((int(bad.sum()), 2)) * IMAGE_SIZE
        return x1, x2

    return make


def _px(make):
    return lambda n, rng: _to_px(*make(n, rng))


# kind -> generator(n, rng) of pixel correspondences for estimate_two_view on IMAGE_SIZE.
SCENE_KINDS = {
    "scene": _px(lambda n, rng: scene(n, rng, noise=0.5 / SCALE)),
    "random": lambda n, rng: (rng.random((n, 2)) * IMAGE_SIZE, rng.random((n, 2)) * IMAGE_SIZE),
    "outliers_60": _with_outliers(0.6),
    "outliers_90": _with_outliers(0.9),
    "planar": _px(lambda n, rng: scene(n, rng, planar=True)),
    "pure_rotation": _px(lambda n, rng: scene(n, rng, baseline=0.0)),
    "tiny_baseline": _px(lambda n, rng: scene(n, rng, baseline=1e-9)),
    "lambda_zero": _px(lambda n, rng: scene(n, rng, lambdas=(0.0, 0.0))),
    "near_centre": _px(lambda n, rng: tuple(x * 0.01 for x in scene(n, rng))),
    "duplicates": _px(_with_duplicates),
    "identical": lambda n, rng: (np.tile(CENTRE + rng.normal(size=2), (n, 1)),) * 2,
    "zeros": lambda n, rng: (np.zeros((n, 2)), np.zeros((n, 2))),
    "collinear": _px(_on_line),
    "circle": _px(_on_circle),
    "outside_image": lambda n, rng: tuple(x * 100.0 for x in _to_px(*scene(n, rng))),
    "huge": lambda n, rng: tuple(x * 1e8 for x in _to_px(*scene(n, rng))),
    "tiny": lambda n, rng: tuple(x * 1e-12 for x in _to_px(*scene(n, rng))),
}


def scene_input(kind: str, n: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """`n` pixel correspondences of `kind` on an image of IMAGE_SIZE."""
    x1, x2 = SCENE_KINDS[kind](n, rng)
    return np.ascontiguousarray(x1, dtype=float), np.ascontiguousarray(x2, dtype=float)
