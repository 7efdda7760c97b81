"""The one-parameter division camera model.

A distorted point ``p_d`` (relative to the distortion centre) undistorts to
``p_u = p_d / (1 + λ |p_d|²)``, homogeneous ``(x_d, y_d, 1 + λ r_d²)``. λ is
always in the units of the coordinates it acts on:

* ``lambda_n``  normalized coordinates ``(x_px - c) / s``, ``s = max(w, h) / 2``;
* ``lambda_px`` pixel coordinates relative to ``c``: ``lambda_px = lambda_n / s²``;
* COLMAP ``k``  calibrated coordinates ``(x_px - c) / f``: ``k = lambda_n (f / s)²``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from radialinit._validate import as_points, check_finite, check_point2, check_positive

__all__ = [
    "Normalization",
    "lift",
    "undistort",
    "distort",
    "lambda_n_to_px",
    "lambda_px_to_n",
    "lambda_n_to_k",
    "k_to_lambda_n",
    "camera_from_lambda",
    "lambda_from_camera",
]


@dataclass(frozen=True)
class Normalization:
    """Pixel ↔ normalized coordinates: ``x_n = (x_px - center) / scale``."""

    center: tuple[float, float]
    scale: float

    def __post_init__(self):
        object.__setattr__(self, "center", check_point2(self.center, "center"))
        object.__setattr__(self, "scale", check_positive(self.scale, "scale"))

    @classmethod
    def from_image_size(cls, width: float, height: float, principal_point=None) -> "Normalization":
        """The seed paper's normalization: centre at the principal point (default
        the image centre), scale ``max(w, h) / 2`` so the image spans about [-1, 1]."""
        check_positive(width, "width")
        check_positive(height, "height")
        if principal_point is None:
            principal_point = (width / 2.0, height / 2.0)
        center = check_point2(principal_point, "principal_point")
        return cls(center=center, scale=max(float(width), float(height)) / 2.0)

    def normalize(self, x_px) -> np.ndarray:
        return (as_points(x_px, "x_px") - np.asarray(self.center)) / self.scale

    def denormalize(self, x_n) -> np.ndarray:
        return as_points(x_n, "x_n") * self.scale + np.asarray(self.center)


def lift(x_d, lam: float) -> np.ndarray:
    """Homogeneous undistorted points ``(x_d, y_d, 1 + λ r_d²)``, shape (N, 3).
    Valid for every point, including those the model maps to infinity."""
    x = as_points(x_d, "x_d")
    w = 1.0 + check_finite(lam, "lam") * np.einsum("ij,ij->i", x, x)
    return np.column_stack([x, w])


def undistort(x_d, lam: float) -> np.ndarray:
    """Exact undistortion ``p_d / (1 + λ r_d²)``. Points with ``1 + λ r_d² <= 0``
    (at or beyond 90° from the axis, only reachable for λ < 0) have no finite
    image point and come back as NaN."""
    h = lift(x_d, lam)
    out = np.full((len(h), 2), np.nan)
    ok = h[:, 2] > 0
    out[ok] = h[ok, :2] / h[ok, 2:]
    return out


def distort(x_u, lam: float) -> np.ndarray:
    """Inverse of :func:`undistort` in closed form.

    ``r_u = r_d / (1 + λ r_d²)`` has the root continuous in λ
    ``r_d = 2 r_u / (1 + sqrt(1 - 4 λ r_u²))``; for λ > 0 and ``r_u > 1 / (2 sqrt λ)``
    it has no real root and the point comes back as NaN.
    """
    x = as_points(x_u, "x_u")
    disc = 1.0 - 4.0 * check_finite(lam, "lam") * np.einsum("ij,ij->i", x, x)
    with np.errstate(invalid="ignore"):
        factor = 2.0 / (1.0 + np.sqrt(disc))
    factor[disc < 0] = np.nan
    return x * factor[:, None]


def _finite_result(value: float, what: str) -> float:
    if not np.isfinite(value):
        raise ValueError(f"{what} overflows: the arguments are out of any useful range")
    return value


def lambda_n_to_px(lambda_n: float, scale: float) -> float:
    lam, s = check_finite(lambda_n, "lambda_n"), check_positive(scale, "scale")
    return _finite_result(lam / s**2, "lambda_px")


def lambda_px_to_n(lambda_px: float, scale: float) -> float:
    lam, s = check_finite(lambda_px, "lambda_px"), check_positive(scale, "scale")
    return _finite_result(lam * s**2, "lambda_n")


def lambda_n_to_k(lambda_n: float, focal: float, scale: float) -> float:
    """COLMAP's division ``k`` (calibrated units) from ``lambda_n``: ``k = λ_n (f/s)²``."""
    lam, f, s = check_finite(lambda_n, "lambda_n"), check_positive(focal, "focal"), check_positive(scale, "scale")
    return _finite_result(lam * (f / s) ** 2, "k")


def k_to_lambda_n(k: float, focal: float, scale: float) -> float:
    k, f, s = check_finite(k, "k"), check_positive(focal, "focal"), check_positive(scale, "scale")
    return _finite_result(k * (s / f) ** 2, "lambda_n")


def camera_from_lambda(
    lambda_n: float,
    focal: float,
    width: int,
    height: int,
    principal_point=None,
    model: str = "SIMPLE_DIVISION",
    camera_id: int | None = None,
):
    """A ``pycolmap.Camera`` (``SIMPLE_DIVISION`` or ``DIVISION``) whose
    undistortion equals the division model with ``lambda_n`` in the
    normalization of ``Normalization.from_image_size(width, height, principal_point)``."""
    import pycolmap

    for v, name in ((width, "width"), (height, "height")):
        if not float(check_positive(v, name)).is_integer():
            raise ValueError(f"{name} must be a whole number of pixels, got {v!r}")
    if camera_id is not None and (not isinstance(camera_id, (int, np.integer)) or camera_id < 0):
        raise ValueError(f"camera_id must be a non-negative integer, got {camera_id!r}")
    norm = Normalization.from_image_size(width, height, principal_point)
    k = lambda_n_to_k(lambda_n, focal, norm.scale)
    cx, cy = norm.center
    if model == "SIMPLE_DIVISION":
        params = [focal, cx, cy, k]
    elif model == "DIVISION":
        params = [focal, focal, cx, cy, k]
    else:
        raise ValueError(f"model must be 'SIMPLE_DIVISION' or 'DIVISION', got {model!r}")
    cam = pycolmap.Camera(model=model, width=int(width), height=int(height), params=params)
    if camera_id is not None:
        cam.camera_id = int(camera_id)
    return cam


def lambda_from_camera(camera) -> tuple[float, Normalization]:
    """``(lambda_n, normalization)`` of a ``SIMPLE_DIVISION`` or ``DIVISION``
    camera. For ``DIVISION`` with ``fx != fy`` the model is not radially
    symmetric in pixels; refused unless they agree to 1e-9 relative."""
    if not hasattr(camera, "model") or not hasattr(camera, "params"):
        raise ValueError(f"camera must be a pycolmap.Camera, got {type(camera).__name__}")
    name = camera.model.name
    p = np.asarray(camera.params, dtype=float)
    if not np.all(np.isfinite(p)):
        raise ValueError(f"camera params must be finite, got {list(p)}")
    if name == "SIMPLE_DIVISION":
        f, cx, cy, k = p
    elif name == "DIVISION":
        fx, fy, cx, cy, k = p
        if abs(fx - fy) > 1e-9 * max(abs(fx), abs(fy)):
            raise ValueError(f"camera has fx={fx} != fy={fy}: no single lambda_n describes it")
        f = fx
    else:
        raise ValueError(f"camera model must be SIMPLE_DIVISION or DIVISION, got {name}")
    norm = Normalization.from_image_size(camera.width, camera.height, (cx, cy))
    return k_to_lambda_n(k, f, norm.scale), norm
