"""The seed paper's synthetic protocol (Kukelova et al. 2010, §6.1).

1. 3-D points drawn uniformly in a cube and seen by two displaced cameras;
   M% of the correspondences are projections of such points (matches), the
   rest random points uniform in each image (mismatches).
2. Each image gets its own division distortion λ (normalized units).
3. Gaussian noise of standard deviation σ is added to the distorted pixels.

Geometry (fixed so that instances are comparable, randomised so that they are
not all alike): camera 1 at the origin looking along +z; the cube of side
``cube_side`` centred at distance ``cube_distance``, 6-20° off camera 1's
axis; camera 2 displaced by ``baseline`` in a random direction and rotated to
look at a random point of the cube's central half, with a random roll. The focal length defaults to ``s = max(w, h) / 2`` pixels
(normalized focal 1, a 90° undistorted field of view across the image width),
so that with λ < 0 the visible field is wider than 90°.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from radialinit._validate import check_finite, check_positive
from radialinit.division import Normalization, distort

__all__ = ["TwoViewProblem", "make_two_view", "minimal_instances", "skew", "rotation_matrix"]


def skew(v) -> np.ndarray:
    x, y, z = np.asarray(v, dtype=float).reshape(3)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rotation_matrix(axis, angle: float) -> np.ndarray:
    """Rodrigues' formula."""
    a = np.asarray(axis, dtype=float).reshape(3)
    if not np.linalg.norm(a) > 0:
        raise ValueError(f"axis must be a non-zero 3-vector, got {axis!r}")
    a = a / np.linalg.norm(a)
    K = skew(a)
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


def canonical(M: np.ndarray) -> np.ndarray:
    """Unit Frobenius norm, largest-magnitude entry positive (the sign convention of every F and E here)."""
    M = np.asarray(M, dtype=float)
    M = M / np.linalg.norm(M)
    return M if M.flat[np.argmax(np.abs(M))] > 0 else -M


@dataclass
class TwoViewProblem:
    """One synthetic two-view instance with its ground truth.

    Points: ``x*_px`` distorted pixels (COLMAP convention), ``x*_n`` normalized
    (``(x_px - c)/s``), ``x*_c`` calibrated (``(x_px - c)/f``). ``F`` acts on
    normalized points lifted with ``lambda*_n``; ``E`` on calibrated points
    lifted with ``lambda*_c``; ``R, t`` is cam2_from_cam1.
    """

    x1_px: np.ndarray
    x2_px: np.ndarray
    inliers: np.ndarray
    image_size: tuple[int, int]
    focal: float
    lambda1_n: float
    lambda2_n: float
    R: np.ndarray
    t: np.ndarray
    points3D: np.ndarray
    normalization: Normalization = field(repr=False)

    @property
    def x1_n(self) -> np.ndarray:
        return self.normalization.normalize(self.x1_px)

    @property
    def x2_n(self) -> np.ndarray:
        return self.normalization.normalize(self.x2_px)

    @property
    def x1_c(self) -> np.ndarray:
        return (self.x1_px - np.asarray(self.normalization.center)) / self.focal

    @property
    def x2_c(self) -> np.ndarray:
        return (self.x2_px - np.asarray(self.normalization.center)) / self.focal

    @property
    def lambda1_c(self) -> float:
        return self.lambda1_n * (self.focal / self.normalization.scale) ** 2

    @property
    def lambda2_c(self) -> float:
        return self.lambda2_n * (self.focal / self.normalization.scale) ** 2

    @property
    def K(self) -> np.ndarray:
        cx, cy = self.normalization.center
        return np.array([[self.focal, 0, cx], [0, self.focal, cy], [0, 0, 1.0]])

    @property
    def E(self) -> np.ndarray:
        return canonical(skew(self.t) @ self.R)

    @property
    def F(self) -> np.ndarray:
        """F on normalized coordinates: ``K_n^{-T} E K_n^{-1}``, ``K_n = diag(f/s, f/s, 1)``."""
        kinv = np.diag([self.normalization.scale / self.focal] * 2 + [1.0])
        return canonical(kinv @ skew(self.t) @ self.R @ kinv)


def _look_at(center, target, roll: float) -> np.ndarray:
    """Rotation cam_from_world of a camera at `center` whose +z axis points at `target`."""
    z = np.asarray(target, float) - np.asarray(center, float)
    z /= np.linalg.norm(z)
    up = np.array([0.0, -1.0, 0.0])
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.vstack([x, y, z])
    return rotation_matrix([0, 0, 1], roll) @ R


def _project(X_cam: np.ndarray, focal_n: float, lam: float) -> np.ndarray:
    """Camera-frame points -> distorted normalized coordinates; NaN behind the
    camera or where the division model cannot reach."""
    front = X_cam[:, 2] > 1e-9
    xu = focal_n * X_cam[:, :2] / np.where(front, X_cam[:, 2], 1.0)[:, None]
    xd = distort(xu, lam)
    xd[~front] = np.nan
    return xd


def make_two_view(
    num_points: int = 1000,
    *,
    inlier_ratio: float = 1.0,
    lambda1: float = -0.2,
    lambda2: float | None = None,
    noise_px: float = 0.0,
    image_size: tuple[int, int] = (1000, 1000),
    focal: float | None = None,
    cube_side: float = 2.0,
    cube_distance: float = 1.5,
    baseline: float = 0.6,
    seed=0,
) -> TwoViewProblem:
    """A seeded instance of the protocol with `num_points` correspondences,
    ``round(inlier_ratio · num_points)`` of them true matches."""
    if isinstance(num_points, bool) or not isinstance(num_points, (int, np.integer)) or num_points < 1:
        raise ValueError(f"num_points must be at least 1 (an integer), got {num_points!r}")
    if len(image_size) != 2:
        raise ValueError(f"image_size must be a (width, height) pair, got {image_size!r}")
    if not isinstance(seed, np.random.Generator) and not (isinstance(seed, (int, np.integer)) and seed >= 0):
        raise ValueError(f"seed must be a non-negative integer or a numpy Generator, got {seed!r}")
    if not 0.0 <= inlier_ratio <= 1.0:
        raise ValueError(f"inlier_ratio must be in [0, 1], got {inlier_ratio}")
    if not (np.isfinite(noise_px) and noise_px >= 0):
        raise ValueError(f"noise_px must be non-negative and finite, got {noise_px}")
    for v, name in ((cube_side, "cube_side"), (cube_distance, "cube_distance"), (baseline, "baseline")):
        check_positive(v, name)
    if focal is not None:
        check_positive(focal, "focal")
    check_finite(lambda1, "lambda1")
    if lambda2 is not None:
        check_finite(lambda2, "lambda2")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    lambda2 = lambda1 if lambda2 is None else lambda2
    w, h = image_size
    norm = Normalization.from_image_size(w, h)
    s = norm.scale
    focal = s if focal is None else float(focal)
    half = np.array([w, h]) / (2.0 * s)  # image half-extent in normalized units

    # Neither camera fixates the cube centre: if both optical axes met in a
    # point, the two distortion centres would correspond and F33 = 0 exactly,
    # the chart singularity of the seed's F33 = 1 solvers.
    tilt_axis = np.r_[rng.normal(size=2), 0.0]
    cube_center = rotation_matrix(tilt_axis, rng.uniform(0.1, 0.35)) @ np.array([0.0, 0.0, cube_distance])
    direction = rng.normal(size=3) * np.array([1.0, 1.0, 0.3])
    C2 = baseline * direction / np.linalg.norm(direction)
    target = cube_center + 0.5 * cube_side * (rng.random(3) - 0.5)
    R = _look_at(C2, target, rng.uniform(-0.2, 0.2))
    t = -R @ C2

    n_true = int(round(inlier_ratio * num_points))
    X, x1, x2 = [], [], []
    have = 0
    for _ in range(1000):
        if have >= n_true:
            break
        P = cube_center + cube_side * (rng.random((max(4 * (n_true - have), 64), 3)) - 0.5)
        a = _project(P, focal / s, lambda1)
        b = _project(P @ R.T + t, focal / s, lambda2)
        ok = np.all(np.isfinite(a) & np.isfinite(b) & (np.abs(a) < half) & (np.abs(b) < half), axis=1)
        X.append(P[ok]), x1.append(a[ok]), x2.append(b[ok])
        have += int(ok.sum())
    if have < n_true:
        raise ValueError("the cube is not visible in both cameras; check the geometry arguments")
    X = np.concatenate(X)[:n_true]
    x1 = np.concatenate(x1)[:n_true] * s + norm.center
    x2 = np.concatenate(x2)[:n_true] * s + norm.center

    n_false = num_points - n_true
    x1 = np.vstack([x1, rng.random((n_false, 2)) * [w, h]])
    x2 = np.vstack([x2, rng.random((n_false, 2)) * [w, h]])
    inliers = np.r_[np.ones(n_true, bool), np.zeros(n_false, bool)]
    order = rng.permutation(num_points)
    if noise_px > 0:
        x1 = x1 + rng.normal(scale=noise_px, size=x1.shape)
        x2 = x2 + rng.normal(scale=noise_px, size=x2.shape)
    return TwoViewProblem(
        x1_px=x1[order], x2_px=x2[order], inliers=inliers[order], image_size=(w, h), focal=focal,
        lambda1_n=float(lambda1), lambda2_n=float(lambda2), R=R, t=t,
        points3D=np.vstack([X, np.full((n_false, 3), np.nan)])[order], normalization=norm,
    )


def minimal_instances(
    num_points: int,
    count: int,
    *,
    lambda1=(-0.8, 0.1),
    lambda2=None,
    noise_px: float = 0.0,
    calibrated: bool = False,
    seed: int = 0,
):
    """`count` noise-free (or noisy) instances of `num_points` true matches,
    for solver tests and benchmarks.

    `lambda1`/`lambda2` are numbers (fixed) or ``(low, high)`` ranges drawn
    uniformly per instance; ``lambda2=None`` means equal to ``lambda1``.
    Returns ``(x1s, x2s, gt)``: ``(count, num_points, 2)`` arrays of normalized
    (or, with ``calibrated``, calibrated) coordinates and a list of
    :class:`TwoViewProblem`.
    """
    if count < 0:
        raise ValueError(f"count must be non-negative, got {count}")
    for spec, name in ((lambda1, "lambda1"), (lambda2, "lambda2")):
        if isinstance(spec, tuple) and not (len(spec) == 2 and np.all(np.isfinite(spec)) and spec[0] <= spec[1]):
            raise ValueError(f"{name} must be a number or a finite (low, high) range, got {spec!r}")
    rng = np.random.default_rng(seed)

    def draw(spec):
        return float(rng.uniform(*spec)) if isinstance(spec, tuple) else float(spec)

    x1s = np.empty((count, num_points, 2))
    x2s = np.empty((count, num_points, 2))
    gts = []
    for i in range(count):
        l1 = draw(lambda1)
        l2 = l1 if lambda2 is None else draw(lambda2)
        p = make_two_view(num_points, lambda1=l1, lambda2=l2, noise_px=noise_px, seed=rng)
        x1s[i], x2s[i] = (p.x1_c, p.x2_c) if calibrated else (p.x1_n, p.x2_n)
        gts.append(p)
    return x1s, x2s, gts
