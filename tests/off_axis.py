"""Synthetic two-view instances whose F has F33 ≠ 0, for the F33 = 1 solvers.

``synthetic.make_two_view`` points both principal axes at the cube centre, so
the two distortion centres are corresponding points and F33 = 0 exactly: the
point at infinity of the seed's chart F33 = 1 (§4.1), where an F33 = 1 solver
cannot find the true solution. Here camera 1 is tilted (cameras that do not
fixate one point) and its view of the same scene re-projected.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from radialinit import synthetic
from radialinit.division import distort


@dataclass
class OffAxisTruth:
    """Ground truth with the attributes solver_metrics.ground_truth reads."""

    F: np.ndarray
    lambda1_n: float
    lambda2_n: float

    # The focal length is the normalisation scale (make_two_view's default), so
    # calibrated and normalized coordinates coincide and F is an essential matrix.
    @property
    def E(self) -> np.ndarray:
        return self.F

    @property
    def lambda1_c(self) -> float:
        return self.lambda1_n

    @property
    def lambda2_c(self) -> float:
        return self.lambda2_n


def _draw(rng, spec) -> float:
    return float(rng.uniform(*spec)) if isinstance(spec, tuple) else float(spec)


def off_axis_instances(count: int, lambda1, lambda2, noise_px: float = 0.0, seed: int = 0,
                       tilt: float = 0.5, num_points: int = 9):
    """``(x1s, x2s, gts)`` like ``synthetic.minimal_instances(num_points, ...)``
    (normalized coordinates) with camera 1 turned by `tilt` rad about a random
    axis; gts carry ``F, lambda1_n, lambda2_n`` as solver_metrics reads them
    (and ``E, lambda*_c`` for E solvers). ``lambda2=None``: equal to lambda1."""
    rng = np.random.default_rng(seed)
    x1s, x2s, gts = np.empty((count, num_points, 2)), np.empty((count, num_points, 2)), []
    i = 0
    while i < count:
        l1 = _draw(rng, lambda1)
        l2 = l1 if lambda2 is None else _draw(rng, lambda2)
        p = synthetic.make_two_view(num_points, lambda1=l1, lambda2=l2, seed=rng)
        R1 = synthetic.rotation_matrix(rng.normal(size=3), tilt)
        X1 = p.points3D @ R1.T
        if np.any(X1[:, 2] <= 0.1):
            continue
        x1 = distort(X1[:, :2] / X1[:, 2:], l1)
        if not np.all(np.abs(x1) < 1.0):
            continue
        s = p.normalization.scale
        x1s[i] = x1 + rng.normal(scale=noise_px / s, size=x1.shape)
        x2s[i] = p.x2_n + rng.normal(scale=noise_px / s, size=x1.shape)
        gts.append(OffAxisTruth(synthetic.canonical(synthetic.skew(p.t) @ p.R @ R1.T), l1, l2))
        i += 1
    return x1s, x2s, gts

