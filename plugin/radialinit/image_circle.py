"""The image circle of a fisheye lens: where the lens's field ends inside the
sensor, the image is dark, and the boundary of the lit disc is a circle centred
on the principal point (for a radially symmetric lens).

:func:`detect_image_circle` finds it in the mean of a camera's images: along
720 rays from the centre, the strongest fall of brightness beyond which the ray
stays dark; a RANSAC circle through those points (Kåsa's algebraic fit), cast
again from its centre. It reports nothing when no circle is visible (the field
covers the sensor, or the dark parts do not follow a circle).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

__all__ = ["ImageCircle", "detect_image_circle", "fit_circle"]

MAX_IMAGES = 20
TOLERANCE_PX = 1.5  # distance of a boundary point to its circle
MIN_POINTS = 60  # boundary points on the circle (of 720 rays)
MIN_INLIER_FRACTION = 0.5  # of the rays that found an edge
MIN_ARC_DEG = 180.0  # angular extent of the visible boundary


@dataclass(frozen=True)
class ImageCircle:
    """A circle in COLMAP pixels (centre of the first pixel at (0.5, 0.5))."""

    center: tuple[float, float]
    radius: float
    rms_px: float
    arc_deg: float
    num_points: int

    def to_dict(self) -> dict:
        return {"center": [float(v) for v in self.center], "radius": float(self.radius),
                "rms_px": float(self.rms_px), "arc_deg": float(self.arc_deg), "num_points": int(self.num_points)}


def fit_circle(points) -> tuple[np.ndarray, float]:
    """Least-squares circle ``|p - c|² = r²`` through (N, 2) points, linear in
    ``(c, r² - |c|²)`` (Kåsa's fit); returns ``(c, r)``."""
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3 or not np.all(np.isfinite(p)):
        raise ValueError("points must be a finite (N, 2) array with N >= 3")
    A = np.column_stack([2.0 * p, np.ones(len(p))])
    sol, *_ = np.linalg.lstsq(A, np.sum(p * p, axis=1), rcond=None)
    c = sol[:2]
    return c, float(np.sqrt(max(sol[2] + c @ c, 0.0)))


def _mean_image(paths) -> np.ndarray | None:
    acc, n = None, 0
    for path in list(paths)[:MAX_IMAGES]:
        img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        if img is None:
            continue
        if acc is None:
            acc = np.zeros(img.shape, np.float64)
        if img.shape != acc.shape:
            continue
        acc += img
        n += 1
    return None if n == 0 else (acc / n).astype(np.float32)


def _edge_points(mean: np.ndarray, center, num_rays: int = 720) -> np.ndarray:
    """Along rays from ``center``, the strongest fall of the blurred mean image
    that leaves the rest of the ray dark: the lens's field ending."""
    h, w = mean.shape
    g = cv2.GaussianBlur(mean, (0, 0), 1.5)
    r = np.arange(5.0, np.hypot(w, h), 0.5)
    pts = []
    for a in np.linspace(0.0, 2.0 * np.pi, num_rays, endpoint=False):
        x, y = center[0] + r * np.cos(a) - 0.5, center[1] + r * np.sin(a) - 0.5
        ok = (x >= 1) & (x < w - 2) & (y >= 1) & (y < h - 2)
        if ok.sum() < 20:
            continue
        v = cv2.remap(g, x[ok].astype(np.float32)[None], y[ok].astype(np.float32)[None], cv2.INTER_LINEAR)[0]
        dv = np.gradient(v, r[ok])
        k = int(np.argmin(dv))
        if k < 2 or k > len(v) - 6 or dv[k] > -0.5:
            continue
        if np.median(v[k + 4:]) > 0.5 * np.median(v[:k]):  # not dark beyond: an edge of the scene
            continue
        pts.append((x[ok][k] + 0.5, y[ok][k] + 0.5))
    return np.array(pts).reshape(-1, 2)


def _robust_circle(points, tol_px: float, rng) -> tuple[np.ndarray, float, np.ndarray]:
    """RANSAC over 3-point circles, then least squares on the inliers."""
    best = np.zeros(len(points), bool)
    for _ in range(300):
        c, r = fit_circle(points[rng.choice(len(points), 3, replace=False)])
        inl = np.abs(np.linalg.norm(points - c, axis=1) - r) < tol_px
        if inl.sum() > best.sum():
            best = inl
    for _ in range(3):
        c, r = fit_circle(points[best])
        best = np.abs(np.linalg.norm(points - c, axis=1) - r) < tol_px
    return c, r, best


def _arc_deg(points, center) -> float:
    """Angular extent covered by the points around ``center`` (360 minus the largest gap)."""
    a = np.sort(np.degrees(np.arctan2(points[:, 1] - center[1], points[:, 0] - center[0])))
    gaps = np.diff(np.concatenate([a, a[:1] + 360.0]))
    return float(360.0 - gaps.max())


def detect_image_circle(image_paths, size=None, seed: int = 0) -> ImageCircle | None:
    """The image circle seen in ``image_paths`` (images of one camera), or None
    if there is none to see. ``size`` ``(w, h)``: the images' expected size."""
    mean = _mean_image([Path(p) for p in image_paths])
    if mean is None or (size is not None and (mean.shape[1], mean.shape[0]) != tuple(size)):
        return None
    rng = np.random.default_rng(seed)
    center = (mean.shape[1] / 2.0, mean.shape[0] / 2.0)
    for _ in range(2):  # the second pass casts its rays from the first circle's centre
        pts = _edge_points(mean, center)
        if len(pts) < MIN_POINTS:
            return None
        c, r, inl = _robust_circle(pts, TOLERANCE_PX, rng)
        center = (float(c[0]), float(c[1]))
    res = np.linalg.norm(pts[inl] - c, axis=1) - r
    circle = ImageCircle(center, r, float(np.sqrt(np.mean(res**2))), _arc_deg(pts[inl], c), int(inl.sum()))
    if inl.sum() < MIN_POINTS or inl.mean() < MIN_INLIER_FRACTION or circle.arc_deg < MIN_ARC_DEG:
        return None
    return circle
