"""Noise-free minimal instances of wide-angle and fisheye cameras whose points
spread over the whole image disc, for the solvers' stability over the λ range
of real lenses (issue 13: λ_n in [-2, 0.5], λ_c in [-6, 0.5]).

Each image has its own lens in the solver's units (normalized coordinates for
the F solvers, calibrated for the E solvers): a point ``x`` with ``r = |x|``
sees the ray ``(k·x, 1 + λ r²)``, ``k = s/f`` in normalized units (1 in
calibrated units). Rays up to ``MAX_ANGLE`` (100°, a 200° lens) from the axis
are seen, beyond 90° too (``1 + λ r² < 0``, still a valid homogeneous point);
for λ > 0 only the part of the image where ``r ↦ angle`` increases
(``r ≤ 1/√λ``). The image is a rectangle of 512–1280 px per side.

Geometry: points 1.5–5 units in front of camera 1 along rays through
uniformly drawn image points of camera 1, camera 2 rotated by 0.2–0.6 rad about
a random axis and displaced by 0.3–0.6 units in a random direction; a point is
kept if camera 2 sees it. The ground truth is ``F = D2 [t]x R D1`` with
``D_i = diag(k_i, k_i, 1)`` (so ``F = E`` in calibrated units).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from radialinit.synthetic import canonical, rotation_matrix, skew

__all__ = ["Lens", "FisheyeTruth", "random_lens", "fisheye_instances", "MAX_ANGLE"]

MAX_ANGLE = np.deg2rad(100.0)
IMAGE_SIDES = (512, 1280)


@dataclass(frozen=True)
class Lens:
    """One image's lens in solver units: λ, ray scale k and the image half-extents."""

    lam: float
    k: float
    half: tuple[float, float]

    @property
    def max_radius(self) -> float:
        """The largest image radius whose ray is at most MAX_ANGLE off axis
        (and, for λ > 0, on the increasing branch r ≤ 1/√λ)."""
        if self.lam > 0:  # the branch ends at atan(k / (2√λ)) < 90° < MAX_ANGLE
            return 1.0 / np.sqrt(self.lam)
        s, c = np.sin(MAX_ANGLE), np.cos(MAX_ANGLE)
        with np.errstate(divide="ignore"):  # λ = 0: no limit
            return 2.0 * s / (self.k * c + np.sqrt((self.k * c) ** 2 - 4.0 * self.lam * s * s))

    def rays(self, x: np.ndarray) -> np.ndarray:
        """Unit rays of image points (N, 2)."""
        r2 = np.einsum("ij,ij->i", x, x)
        u = np.column_stack([self.k * x, 1.0 + self.lam * r2])
        return u / np.linalg.norm(u, axis=1, keepdims=True)

    def project(self, d: np.ndarray) -> np.ndarray:
        """Image points of unit rays (N, 3); NaN where the image does not see them.

        ``(k r, 1 + λ r²) ∝ (ρ, c)`` for a ray of off-axis part ρ and axial part
        c: ``λ ρ r² − k c r + ρ = 0``, the root continuous at ρ = 0
        ``r = 2ρ / (k c + √(k² c² − 4 λ ρ²))``."""
        rho = np.hypot(d[:, 0], d[:, 1])
        disc = (self.k * d[:, 2]) ** 2 - 4.0 * self.lam * rho**2
        with np.errstate(invalid="ignore", divide="ignore"):
            r = 2.0 * rho / (self.k * d[:, 2] + np.sqrt(disc))
            x = d[:, :2] * np.where(rho > 0, r / rho, 0.0)[:, None]
        ok = (disc >= 0) & (np.arctan2(rho, d[:, 2]) <= MAX_ANGLE) & (r >= 0) & (r <= self.max_radius)
        ok &= np.all(np.abs(x) <= self.half, axis=1)
        x[~ok] = np.nan
        return x

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """`n` image points uniform over the visible part of the image."""
        R = self.max_radius
        half = np.minimum(self.half, R)
        out = np.empty((0, 2))
        while len(out) < n:
            x = rng.uniform(-half, half, size=(4 * n, 2))
            out = np.vstack([out, x[np.hypot(x[:, 0], x[:, 1]) <= R]])
        return out[:n]


@dataclass(frozen=True)
class FisheyeTruth:
    """Ground truth in solver units, with the attributes tests/solver_metrics.py reads."""

    M: np.ndarray
    lambda1: float
    lambda2: float
    lens1: Lens
    lens2: Lens

    F = E = property(lambda self: self.M)
    lambda1_n = lambda1_c = property(lambda self: self.lambda1)
    lambda2_n = lambda2_c = property(lambda self: self.lambda2)


def random_lens(lam: float, calibrated: bool, rng: np.random.Generator, width: int, height: int) -> Lens:
    """A lens with this λ on a `width` × `height` image. Normalized units: the
    focal length f = s/k with k uniform in [0.5, 2]. Calibrated units: f such
    that the same lens has a normalized λ_n = λ (s/f)² uniform in [-2, -0.2]
    (λ < 0) or [0.05, 0.5] (λ > 0), f/s clipped to [0.3, 3]."""
    s = max(width, height) / 2.0
    if calibrated:
        lam_n = rng.uniform(-2.0, -0.2) if lam < 0 else rng.uniform(0.05, 0.5)
        f = s * float(np.clip(np.sqrt(lam / lam_n), 0.3, 3.0))
        return Lens(lam, 1.0, (width / (2 * f), height / (2 * f)))
    return Lens(lam, rng.uniform(0.5, 2.0), (width / (2 * s), height / (2 * s)))


def _two_view(n: int, lens1: Lens, lens2: Lens, rng: np.random.Generator):
    R = rotation_matrix(rng.normal(size=3), rng.uniform(0.2, 0.6))
    d = rng.normal(size=3)
    t = rng.uniform(0.3, 0.6) * d / np.linalg.norm(d)
    x1, x2 = np.empty((0, 2)), np.empty((0, 2))
    for _ in range(100):
        a = lens1.sample(4 * n, rng)
        X = lens1.rays(a) * rng.uniform(1.5, 5.0, size=(len(a), 1))
        X2 = X @ R.T + t
        b = lens2.project(X2 / np.linalg.norm(X2, axis=1, keepdims=True))
        ok = np.all(np.isfinite(b), axis=1)
        x1, x2 = np.vstack([x1, a[ok]]), np.vstack([x2, b[ok]])
        if len(x1) >= n:
            D1, D2 = np.diag([lens1.k, lens1.k, 1.0]), np.diag([lens2.k, lens2.k, 1.0])
            truth = FisheyeTruth(canonical(D2 @ skew(t) @ R @ D1), lens1.lam, lens2.lam, lens1, lens2)
            return x1[:n], x2[:n], truth
    return None


def fisheye_instances(num_points: int, count: int, *, lambda1, lambda2=None, calibrated: bool = False,
                      seed: int = 0):
    """`count` noise-free instances of `num_points` correspondences.

    `lambda1`/`lambda2` are numbers or ``(low, high)`` ranges drawn uniformly
    per instance, in the solver's units; ``lambda2=None`` means the same λ and
    lens in both images (single-λ problems), otherwise each image has its own
    lens. Returns ``(x1s, x2s, truths)`` as synthetic.minimal_instances does.
    """
    if count < 0 or num_points < 1:
        raise ValueError(f"need count >= 0 and num_points >= 1, got {count}, {num_points}")
    rng = np.random.default_rng(seed)

    def draw(spec):
        return float(rng.uniform(*spec)) if isinstance(spec, tuple) else float(spec)

    x1s, x2s, truths = np.empty((count, num_points, 2)), np.empty((count, num_points, 2)), []
    i = 0
    while i < count:
        width, height = rng.integers(IMAGE_SIDES[0], IMAGE_SIDES[1] + 1, size=2)
        lens1 = random_lens(draw(lambda1), calibrated, rng, width, height)
        lens2 = lens1 if lambda2 is None else random_lens(draw(lambda2), calibrated, rng, width, height)
        made = _two_view(num_points, lens1, lens2, rng)
        if made is None:  # camera 2 sees (almost) nothing of camera 1's field: draw again
            continue
        x1s[i], x2s[i], truth = made
        truths.append(truth)
        i += 1
    return x1s, x2s, truths
