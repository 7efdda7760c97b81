"""Ray casting of textured scenes made of rectangles (planes, boxes) through
a distorting camera, to make fisheye photographs with known ground truth.

* Cameras follow COLMAP exactly (pixel centres at ``i + 0.5``, camera frame
  x right, y down, z forward): :class:`DivisionCamera` (``SIMPLE_DIVISION``),
  :class:`EquidistantCamera` (``OPENCV_FISHEYE`` with ``k1..k4 = 0``, i.e.
  ``r = f θ``), :class:`PinholeCamera` (``SIMPLE_PINHOLE``),
  :class:`KannalaBrandtCamera` (``OPENCV_FISHEYE``, also beyond 90°) and
  :class:`UnifiedCamera` (Mei's model, which COLMAP lacks: it gives its best
  ``OPENCV_FISHEYE`` fit). Pixels outside a lens's image circle
  (``camera.valid``) render black.
* Poses are ``cam_from_world``: ``X_cam = R X_world + t`` (:class:`Pose`).
* A scene is a list of :class:`Quad` (a parallelogram with a
  :class:`Texture`), lights and a sky. :func:`render` casts ``ss × ss`` rays
  per pixel (supersampling), shades Lambertian surfaces with hard shadows and
  samples textures trilinearly from a mip pyramid chosen by the ray footprint.
* :func:`photo` turns linear radiance into an 8-bit photograph (vignetting,
  sensor noise, sRGB-like gamma).

Every step is vectorised in numpy; the rays are processed in chunks.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from radialinit._validate import check_positive

__all__ = [
    "DivisionCamera",
    "EquidistantCamera",
    "KannalaBrandtCamera",
    "UnifiedCamera",
    "PinholeCamera",
    "Pose",
    "Texture",
    "Quad",
    "PointLight",
    "DirectionalLight",
    "Scene",
    "box",
    "render",
    "photo",
    "pixel_centers",
    "pixel_angular_size",
]


# ----------------------------------------------------------------- cameras


def pixel_centers(width: int, height: int) -> np.ndarray:
    """(H*W, 2) pixel centres in COLMAP's convention, row-major."""
    xs, ys = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    return np.column_stack([xs.ravel(), ys.ravel()])


class _Camera:
    """What every camera shares. A subclass maps pixels to calibrated points
    ``x0`` (``_calibrated``, ``_pixels``), calibrated points to rays (``_rays``)
    and back (``_calibrated_from_ray``), and bounds the calibrated radius of
    its image circle (``_r0_max``; pixels beyond it see nothing)."""

    _r0_max = np.inf

    def _check(self, positive=(), finite=()):
        for name in ("width", "height"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"{name} must be a positive integer, got {v!r}")
        for name in positive:
            check_positive(getattr(self, name), name)
        for name in finite:
            if not np.isfinite(float(getattr(self, name))):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)!r}")

    def unproject(self, x_px) -> np.ndarray:
        """Unit viewing rays (N, 3) in the camera frame of pixels (N, 2)."""
        rays = self._rays(self._calibrated(x_px))
        return rays / np.linalg.norm(rays, axis=1, keepdims=True)

    def project(self, X_cam) -> np.ndarray:
        """Pixels (N, 2) of camera-frame points (N, 3) (directions are enough)."""
        X = np.asarray(X_cam, dtype=float).reshape(-1, 3)
        return self._pixels(self._calibrated_from_ray(X))

    def valid(self, x_px) -> np.ndarray:
        """(N,) bool: the pixels inside the lens's image circle (the others are
        black in a photograph)."""
        x0 = self._calibrated(x_px)
        return np.hypot(x0[:, 0], x0[:, 1]) <= self._r0_max

    def to_pycolmap(self, camera_id: int = 1):
        import pycolmap

        cam = pycolmap.Camera(
            model=self.colmap_model, width=int(self.width), height=int(self.height), params=list(self.colmap_params)
        )
        cam.camera_id = int(camera_id)
        return cam

    def angle_deg(self, x1_px, x2_px) -> float:
        """Angle in degrees between the viewing rays of two pixels."""
        a, b = self.unproject([x1_px, x2_px])
        return float(np.degrees(np.arccos(np.clip(a @ b, -1.0, 1.0))))

    def fov_deg(self) -> dict:
        """Horizontal, vertical (through the principal point) and diagonal
        (corner to corner) field of view in degrees."""
        w, h = self.width, self.height
        return {
            "horizontal": self.angle_deg((0.0, self.cy), (w, self.cy)),
            "vertical": self.angle_deg((self.cx, 0.0), (self.cx, h)),
            "diagonal": self.angle_deg((0.0, 0.0), (w, h)),
        }


@dataclass(frozen=True)
class _RadialCamera(_Camera):
    """Shared part of the models with one focal length: ``x0 = (x - c) / f``."""

    width: int
    height: int
    f: float
    cx: float
    cy: float

    def __post_init__(self):
        self._check(positive=("f",), finite=("cx", "cy") + (("k",) if hasattr(self, "k") else ()))

    def _calibrated(self, x_px) -> np.ndarray:
        x = np.asarray(x_px, dtype=float).reshape(-1, 2)
        return (x - (self.cx, self.cy)) / self.f

    def _pixels(self, x0) -> np.ndarray:
        return x0 * self.f + (self.cx, self.cy)


@dataclass(frozen=True)
class DivisionCamera(_RadialCamera):
    """COLMAP ``SIMPLE_DIVISION`` (f, cx, cy, k): the ray of ``x0`` is
    ``(x0, 1 + k |x0|²)``. With k > 0 the image circle ends where the
    model folds over, ``|x0| = 1 / sqrt(k)``; with k <= 0 it is unbounded."""

    k: float = 0.0
    colmap_model = "SIMPLE_DIVISION"

    @property
    def colmap_params(self) -> tuple:
        return (self.f, self.cx, self.cy, self.k)

    @property
    def _r0_max(self) -> float:
        return 1.0 / np.sqrt(self.k) if self.k > 0 else np.inf

    def _rays(self, x0):
        return np.column_stack([x0, 1.0 + self.k * np.einsum("ij,ij->i", x0, x0)])

    def _calibrated_from_ray(self, X):
        # r0 / (1 + k r0²) = ρ / Z, the root continuous in k (also for Z <= 0):
        # r0 = 2ρ / (Z + sqrt(Z² - 4 k ρ²)).
        rho = np.hypot(X[:, 0], X[:, 1])
        with np.errstate(invalid="ignore", divide="ignore"):
            r0 = 2.0 * rho / (X[:, 2] + np.sqrt(X[:, 2] ** 2 - 4.0 * self.k * rho**2))
            scale = np.where(rho > 0, r0 / np.where(rho > 0, rho, 1.0), 1.0 / X[:, 2])
        return X[:, :2] * scale[:, None]


@dataclass(frozen=True)
class EquidistantCamera(_RadialCamera):
    """Equidistant fisheye ``r = f θ`` (Kannala–Brandt with no higher terms):
    COLMAP ``OPENCV_FISHEYE`` with ``fx = fy = f`` and ``k1..k4 = 0``. Equal to
    COLMAP's for θ < 90°; beyond, this model goes on (COLMAP's does not), up
    to θ = 180° (``|x0| = π``)."""

    colmap_model = "OPENCV_FISHEYE"
    _r0_max = np.pi

    @property
    def colmap_params(self) -> tuple:
        return (self.f, self.f, self.cx, self.cy, 0.0, 0.0, 0.0, 0.0)

    def _rays(self, x0):
        theta = np.hypot(x0[:, 0], x0[:, 1])
        sinc = np.sinc(theta / np.pi)  # sin(θ)/θ, 1 at θ = 0
        return np.column_stack([x0 * sinc[:, None], np.cos(theta)])

    def _calibrated_from_ray(self, X):
        rho = np.hypot(X[:, 0], X[:, 1])
        theta = np.arctan2(rho, X[:, 2])
        scale = np.where(rho > 0, theta / np.where(rho > 0, rho, 1.0), 1.0 / np.abs(X[:, 2]))
        return X[:, :2] * scale[:, None]


@dataclass(frozen=True)
class PinholeCamera(_RadialCamera):
    """COLMAP ``SIMPLE_PINHOLE`` (f, cx, cy)."""

    colmap_model = "SIMPLE_PINHOLE"

    @property
    def colmap_params(self) -> tuple:
        return (self.f, self.cx, self.cy)

    def _rays(self, x0):
        return np.column_stack([x0, np.ones(len(x0))])

    def _calibrated_from_ray(self, X):
        with np.errstate(invalid="ignore", divide="ignore"):
            return X[:, :2] / X[:, 2:3]


@dataclass(frozen=True)
class _FisheyeCamera(_Camera):
    """Shared part of the fisheye models with two focal lengths:
    ``x0 = ((x - cx) / fx, (y - cy) / fy)``, and a radially symmetric map
    between the angle θ of a ray off the optical axis and the radius
    ``r0 = |x0|`` (subclasses: ``_radius(θ)`` and its inverse ``_theta(r0)``).

    The image circle ends at ``theta_max``: where the model stops being
    monotone, or at half of ``fov_limit_deg`` (the lens's field of view, its
    field stop), whichever comes first."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    def _validate(self, finite=()):
        self._check(positive=("fx", "fy"), finite=("cx", "cy") + tuple(finite))
        if self.fov_limit_deg is not None and not 0 < self.fov_limit_deg <= 360:
            raise ValueError(f"fov_limit_deg must be in (0, 360], got {self.fov_limit_deg!r}")

    def _calibrated(self, x_px) -> np.ndarray:
        x = np.asarray(x_px, dtype=float).reshape(-1, 2)
        return (x - (self.cx, self.cy)) / (self.fx, self.fy)

    def _pixels(self, x0) -> np.ndarray:
        return x0 * (self.fx, self.fy) + (self.cx, self.cy)

    @cached_property
    def _model_theta_max(self) -> float:
        """The first angle where ``_radius`` stops increasing (or π)."""
        t = np.linspace(0.0, np.pi, 20001)
        with np.errstate(all="ignore"):
            bad = np.flatnonzero(~(np.diff(self._radius(t)) > 0))
        return float(t[bad[0]]) if len(bad) else float(np.pi)

    @property
    def theta_max(self) -> float:
        """Largest angle off the axis (radians) the lens images."""
        limit = np.inf if self.fov_limit_deg is None else np.radians(self.fov_limit_deg) / 2
        return float(min(self._model_theta_max, limit))

    @cached_property
    def _r0_max(self) -> float:
        return float(self._radius(np.array([self.theta_max]))[0])

    @property
    def image_circle_radius(self) -> float:
        """Radius in pixels of the image circle (with ``sqrt(fx fy)``)."""
        return self._r0_max * float(np.sqrt(self.fx * self.fy))

    def _rays(self, x0):
        r0 = np.hypot(x0[:, 0], x0[:, 1])
        theta = self._theta(r0)
        scale = np.sin(theta) / np.where(r0 > 0, r0, 1.0)  # x0 = 0 gives (0, 0, 1)
        return np.column_stack([x0 * scale[:, None], np.cos(theta)])

    def _calibrated_from_ray(self, X):
        rho = np.hypot(X[:, 0], X[:, 1])
        with np.errstate(invalid="ignore", divide="ignore"):
            scale = self._radius(np.arctan2(rho, X[:, 2])) / np.where(rho > 0, rho, 1.0)
        return X[:, :2] * scale[:, None]

    def fov_deg(self) -> dict:
        """Field of view in degrees through the principal point (horizontal,
        vertical) and from corner to corner (diagonal): the sum of the two ends'
        angles off the axis, each capped at ``theta_max`` (so it may exceed
        180°); and ``lens``, the image circle's ``2 theta_max``."""
        w, h = self.width, self.height
        ends = [(0.0, self.cy), (w, self.cy), (self.cx, 0.0), (self.cx, h), (0.0, 0.0), (w, h)]
        theta = np.minimum(np.arccos(np.clip(self.unproject(ends)[:, 2], -1, 1)), self.theta_max)
        deg = np.degrees(theta[0::2] + theta[1::2])
        return {"horizontal": float(deg[0]), "vertical": float(deg[1]), "diagonal": float(deg[2]),
                "lens": float(np.degrees(2 * self.theta_max))}


def _newton(f, df, target, lo, hi, iters=60):
    """Solve ``f(t) = target`` for increasing ``f`` on ``[lo, hi]`` (vectorised)."""
    t = np.clip(target, lo, hi)
    with np.errstate(all="ignore"):
        for _ in range(iters):
            step = (f(t) - target) / np.maximum(df(t), 1e-12)
            t = np.clip(t - step, lo, hi)
            if np.max(np.abs(step), initial=0.0) < 1e-15:
                break
    return t


@dataclass(frozen=True)
class KannalaBrandtCamera(_FisheyeCamera):
    """Kannala–Brandt fisheye, COLMAP ``OPENCV_FISHEYE``
    (fx, fy, cx, cy, k1, k2, k3, k4): a ray at angle θ off the axis
    (``θ = atan2(|(X, Y)|, Z)``, so also beyond 90°) lands at radius
    ``r0 = θ_d = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸)`` in the direction of
    ``(X, Y)``. Equal to COLMAP's for θ < 90° (COLMAP's stops there)."""

    k1: float = 0.0
    k2: float = 0.0
    k3: float = 0.0
    k4: float = 0.0
    fov_limit_deg: float | None = None
    colmap_model = "OPENCV_FISHEYE"

    def __post_init__(self):
        self._validate(finite=("k1", "k2", "k3", "k4"))

    @property
    def colmap_params(self) -> tuple:
        return (self.fx, self.fy, self.cx, self.cy, self.k1, self.k2, self.k3, self.k4)

    def _radius(self, theta):
        t2 = theta * theta
        return theta * (1.0 + t2 * (self.k1 + t2 * (self.k2 + t2 * (self.k3 + t2 * self.k4))))

    def _dradius(self, theta):
        t2 = theta * theta
        return 1.0 + t2 * (3 * self.k1 + t2 * (5 * self.k2 + t2 * (7 * self.k3 + t2 * 9 * self.k4)))

    def _theta(self, r0):
        return _newton(self._radius, self._dradius, r0, 0.0, self._model_theta_max)


@dataclass(frozen=True)
class UnifiedCamera(_FisheyeCamera):
    """Mei's unified (omnidirectional) model with radial distortion
    (fx, fy, cx, cy, xi, k1, k2): the unit ray ``(xs, ys, zs)`` is shifted by
    ``xi`` along z and projected, ``m = (xs, ys) / (zs + xi)``, then distorted,
    ``x0 = m (1 + k1 |m|² + k2 |m|⁴)``. Radially, ``|m| = sin θ / (cos θ + xi)``.
    COLMAP has no such model: ``colmap_model`` / ``colmap_params`` give its
    best ``OPENCV_FISHEYE`` fit (:meth:`opencv_fisheye_fit`)."""

    xi: float
    k1: float = 0.0
    k2: float = 0.0
    fov_limit_deg: float | None = None
    colmap_model = "OPENCV_FISHEYE"

    def __post_init__(self):
        self._validate(finite=("k1", "k2"))
        if not np.isfinite(float(self.xi)) or self.xi < 0:
            raise ValueError(f"xi must be finite and >= 0, got {self.xi!r}")

    def _distort(self, m):
        m2 = m * m
        return m * (1.0 + m2 * (self.k1 + m2 * self.k2))

    def _ddistort(self, m):
        m2 = m * m
        return 1.0 + m2 * (3 * self.k1 + m2 * 5 * self.k2)

    def _radius(self, theta):
        den = np.cos(theta) + self.xi
        with np.errstate(all="ignore"):
            m = np.where(den > 0, np.sin(theta) / np.where(den > 0, den, 1.0), np.nan)
        return self._distort(m)

    def _theta(self, r0):
        t = self._model_theta_max
        m_max = np.sin(t) / (np.cos(t) + self.xi)
        m = _newton(self._distort, self._ddistort, r0, 0.0, m_max)
        m2 = m * m
        fac = (self.xi + np.sqrt(np.maximum(1.0 + (1.0 - self.xi**2) * m2, 0.0))) / (1.0 + m2)
        return np.arctan2(fac * m, fac - self.xi)

    def opencv_fisheye_fit(self, max_theta_deg: float = 89.0, samples: int = 1000):
        """The ``OPENCV_FISHEYE`` camera (same principal point and fx/fy ratio)
        closest to this one by least squares of the projection over
        ``0 <= θ <= min(theta_max, max_theta_deg)``, and its max error there in
        pixels. ``g θ_d(θ) = r0(θ)`` is linear in ``g (1, k1, k2, k3, k4)``, the
        fit's focal lengths are ``g fx, g fy``."""
        t = np.linspace(0.0, min(self.theta_max, np.radians(max_theta_deg)), samples)
        A = np.column_stack([t ** (2 * i + 1) for i in range(5)])
        r = self._radius(t)
        a = np.linalg.lstsq(A, r, rcond=None)[0]
        err = float(np.max(np.abs(A @ a - r)) * max(self.fx, self.fy))
        fit = KannalaBrandtCamera(self.width, self.height, float(a[0] * self.fx), float(a[0] * self.fy), self.cx,
                                  self.cy, *(float(v) for v in a[1:] / a[0]), fov_limit_deg=self.fov_limit_deg)
        return fit, err

    @property
    def colmap_params(self) -> tuple:
        return self.opencv_fisheye_fit()[0].colmap_params


# ------------------------------------------------------------------- poses


@dataclass(frozen=True)
class Pose:
    """``cam_from_world``: ``X_cam = R @ X_world + t``."""

    R: np.ndarray
    t: np.ndarray

    @classmethod
    def look_at(cls, eye, target, up=(0.0, 0.0, 1.0), roll_deg: float = 0.0) -> "Pose":
        """Camera at ``eye`` with its optical axis (z) towards ``target`` and its
        image "up" (-y) as close to ``up`` as possible, then rolled about z."""
        eye = np.asarray(eye, dtype=float)
        z = np.asarray(target, dtype=float) - eye
        z /= np.linalg.norm(z)
        x = np.cross(z, np.asarray(up, dtype=float))
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        c, s = np.cos(np.radians(roll_deg)), np.sin(np.radians(roll_deg))
        x, y = c * x + s * y, -s * x + c * y
        R = np.vstack([x, y, z])
        return cls(R=R, t=-R @ eye)

    @property
    def center(self) -> np.ndarray:
        return -self.R.T @ self.t

    def quaternion_wxyz(self) -> np.ndarray:
        """Unit quaternion (w, x, y, z) of R with w >= 0 (COLMAP's order)."""
        from scipy.spatial.transform import Rotation

        x, y, z, w = Rotation.from_matrix(self.R).as_quat()
        q = np.array([w, x, y, z])
        return q if w >= 0 else -q


# ---------------------------------------------------------------- textures


@dataclass
class Texture:
    """A linear-RGB image (h, w, 3) in [0, 1] with its mip pyramid."""

    image: np.ndarray
    levels: list = field(init=False, repr=False)

    def __post_init__(self):
        img = np.ascontiguousarray(np.asarray(self.image, dtype=np.float32))
        if img.ndim != 3 or img.shape[2] != 3:
            raise ValueError(f"image must be (h, w, 3), got shape {img.shape}")
        self.image = img
        self.levels = [img]
        while min(self.levels[-1].shape[:2]) >= 2:
            a = self.levels[-1]
            h, w = (a.shape[0] // 2) * 2, (a.shape[1] // 2) * 2
            a = a[:h, :w]
            self.levels.append(0.25 * (a[0::2, 0::2] + a[1::2, 0::2] + a[0::2, 1::2] + a[1::2, 1::2]))

    @staticmethod
    def _bilinear(img: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        h, w = img.shape[:2]
        x = np.clip(a * w - 0.5, 0.0, w - 1.0)
        y = np.clip(b * h - 0.5, 0.0, h - 1.0)
        x0 = np.minimum(x.astype(np.int64), w - 2 if w > 1 else 0)
        y0 = np.minimum(y.astype(np.int64), h - 2 if h > 1 else 0)
        x1 = np.minimum(x0 + 1, w - 1)
        y1 = np.minimum(y0 + 1, h - 1)
        fx = (x - x0)[:, None].astype(np.float32)
        fy = (y - y0)[:, None].astype(np.float32)
        top = img[y0, x0] * (1 - fx) + img[y0, x1] * fx
        bottom = img[y1, x0] * (1 - fx) + img[y1, x1] * fx
        return top * (1 - fy) + bottom * fy

    def sample(self, a, b, lod) -> np.ndarray:
        """Colours (N, 3) at texture coordinates ``a, b`` in [0, 1] (a along
        the width), trilinear between mip levels ``floor(lod)`` and
        ``floor(lod) + 1`` (lod 0 = full resolution)."""
        lod = np.clip(np.asarray(lod, dtype=float), 0.0, len(self.levels) - 1.0)
        lo = np.floor(lod).astype(np.int64)
        frac = (lod - lo).astype(np.float32)[:, None]
        out = np.empty((len(a), 3), dtype=np.float32)
        for level in np.unique(lo):
            m = lo == level
            c = self._bilinear(self.levels[level], a[m], b[m])
            if level + 1 < len(self.levels):
                c = c * (1 - frac[m]) + self._bilinear(self.levels[level + 1], a[m], b[m]) * frac[m]
            out[m] = c
        return out


# ------------------------------------------------------------------ scenes


@dataclass
class Quad:
    """The parallelogram ``origin + a·edge_u + b·edge_v``, ``a, b ∈ [0, 1]``,
    textured so that ``a`` runs along the texture width and ``b`` down its
    height (texture row 0 at ``b = 0``)."""

    origin: np.ndarray
    edge_u: np.ndarray
    edge_v: np.ndarray
    texture: Texture

    def __post_init__(self):
        self.origin = np.asarray(self.origin, dtype=float).reshape(3)
        self.edge_u = np.asarray(self.edge_u, dtype=float).reshape(3)
        self.edge_v = np.asarray(self.edge_v, dtype=float).reshape(3)
        n = np.cross(self.edge_u, self.edge_v)
        if np.linalg.norm(n) <= 1e-12:
            raise ValueError("edge_u and edge_v must span a plane")
        self.normal = n / np.linalg.norm(n)

    def point(self, a: float, b: float) -> np.ndarray:
        return self.origin + a * self.edge_u + b * self.edge_v

    @property
    def texel_size(self) -> float:
        """World size of a full-resolution texel (the larger of the two axes)."""
        h, w = self.texture.image.shape[:2]
        return max(np.linalg.norm(self.edge_u) / w, np.linalg.norm(self.edge_v) / h)


@dataclass(frozen=True)
class PointLight:
    position: tuple
    power: tuple  # linear RGB; irradiance = power · cos / distance²


@dataclass(frozen=True)
class DirectionalLight:
    direction: tuple  # direction the light travels (e.g. the sun's rays)
    power: tuple


@dataclass
class Scene:
    """``objects``: each a Quad or a list of Quads (e.g. a :func:`box`); the
    quads of a list are tested only by the rays that enter their bounding box."""

    objects: list
    lights: list = field(default_factory=list)
    ambient: tuple = (0.2, 0.2, 0.2)
    sky: object = None  # callable(world rays (N, 3)) -> linear RGB (N, 3), or None for black
    shadows: bool = True

    @property
    def quads(self) -> list:
        return [q for obj in self.objects for q in (obj if isinstance(obj, list) else [obj])]


def box(center, size, yaw_deg: float, textures) -> list:
    """Six quads of a box of ``size`` centred at ``center``, rotated by
    ``yaw_deg`` about the vertical (z); ``textures`` is one Texture or a list
    of six (±x, ±y, top, bottom); side textures run downward from the top."""
    c = np.asarray(center, dtype=float)
    sx, sy, sz = (float(v) for v in size)
    yaw = np.radians(yaw_deg)
    ex = np.array([np.cos(yaw), np.sin(yaw), 0.0]) * sx
    ey = np.array([-np.sin(yaw), np.cos(yaw), 0.0]) * sy
    ez = np.array([0.0, 0.0, sz])
    if isinstance(textures, Texture):
        textures = [textures] * 6
    o = c - 0.5 * (ex + ey + ez)
    top = o + ez
    faces = [  # oriented so that textures read unmirrored from outside
        (top + ex, ey, -ez),
        (top + ey, -ey, -ez),
        (top + ex + ey, -ex, -ez),
        (top, ex, -ez),
        (top, ex, ey),
        (o, ex, ey),
    ]
    return [Quad(origin, u, v, tex) for (origin, u, v), tex in zip(faces, textures)]


# --------------------------------------------------------------- rendering


class _QuadSet:
    """Quads stacked for vectorised intersection: for a ray ``o + s d`` and
    quad q, ``s = (p_q - o)·n_q / d·n_q`` and the quad coordinates
    ``a = (o - p_q)·u'_q + s d·u'_q``, ``b`` likewise, with ``u', v'`` the
    dual basis of the edges in the plane (so skew parallelograms work)."""

    def __init__(self, quads, first_index):
        self.first = first_index
        self.size = len(quads)
        P = np.array([q.origin for q in quads])
        N = np.array([q.normal for q in quads])
        U = np.array([q.edge_u for q in quads])
        V = np.array([q.edge_v for q in quads])
        Ud = np.cross(V, N)
        Ud /= np.einsum("ij,ij->i", Ud, U)[:, None]
        Vd = np.cross(N, U)
        Vd /= np.einsum("ij,ij->i", Vd, V)[:, None]
        self.M = np.hstack([N.T, Ud.T, Vd.T])  # 3 × 3Q
        self.offsets = np.concatenate([np.einsum("ij,ij->i", P, X) for X in (N, Ud, Vd)])
        corners = np.concatenate([P, P + U, P + V, P + U + V])
        self.lo = corners.min(axis=0) - 1e-6
        self.hi = corners.max(axis=0) + 1e-6

    def enters(self, origins, dirs, limit):
        """Rays whose segment ``[0, limit)`` meets the bounding box (slab test)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / dirs
            t0 = (self.lo - origins) * inv
            t1 = (self.hi - origins) * inv
        near = np.nan_to_num(np.minimum(t0, t1), nan=-np.inf).max(axis=1)
        far = np.nan_to_num(np.maximum(t0, t1), nan=np.inf).min(axis=1)
        return (far >= np.maximum(near, 0.0)) & (near < limit)

    def nearest(self, origins, dirs, eps):
        """(index into this set, distance, a, b) of the nearest hit (inf if none)."""
        Q = self.size
        rel = (dirs @ self.M, origins @ self.M - self.offsets)
        dn, du, dv = (rel[0][:, i * Q : (i + 1) * Q] for i in range(3))
        on, ou, ov = (rel[1][:, i * Q : (i + 1) * Q] for i in range(3))
        with np.errstate(divide="ignore", invalid="ignore"):
            s = -on / dn
        a = ou + s * du
        b = ov + s * dv
        s = np.where((s > eps) & (a >= 0) & (a <= 1) & (b >= 0) & (b <= 1), s, np.inf)
        idx = np.argmin(s, axis=1)
        rows = np.arange(len(idx))
        return idx, s[rows, idx], a[rows, idx], b[rows, idx]


class _Geometry:
    """All quads of a scene: single quads are tested by every ray, grouped
    quads only by the rays that enter the group's bounding box."""

    def __init__(self, scene: Scene):
        self.quads = scene.quads
        self.normals = np.array([q.normal for q in self.quads])
        singles, self.groups, first = [], [], 0
        for obj in scene.objects:
            if isinstance(obj, list):
                self.groups.append(_QuadSet(obj, first))
                first += len(obj)
            else:
                singles.append((first, obj))
                first += 1
        self.single_index = np.array([i for i, _ in singles], dtype=np.int64)
        self.singles = _QuadSet([q for _, q in singles], 0) if singles else None

    def intersect(self, origins, dirs, max_dist=None, eps=1e-6):
        """Nearest hit of each ray ``origins + s dirs`` with ``eps < s < max_dist``:
        (quad index or -1, distance (inf if none), a, b)."""
        n = len(dirs)
        origins = np.broadcast_to(np.asarray(origins, dtype=float), (n, 3))
        best = np.full(n, np.inf) if max_dist is None else np.asarray(max_dist, dtype=float).copy()
        idx = np.full(n, -1, dtype=np.int64)
        a = np.zeros(n)
        b = np.zeros(n)

        def update(rows, qset, to_global):
            i, s, aa, bb = qset.nearest(origins[rows], dirs[rows], eps)
            closer = s < best[rows]
            r = rows[closer]
            best[r], idx[r], a[r], b[r] = s[closer], to_global(i[closer]), aa[closer], bb[closer]

        if self.singles is not None:
            update(np.arange(n), self.singles, lambda i: self.single_index[i])
        for g in self.groups:
            rows = np.flatnonzero(g.enters(origins, dirs, best))
            if len(rows):
                update(rows, g, lambda i, g=g: i + g.first)
        dist = np.where(idx >= 0, best, np.inf)
        return idx, dist, a, b


def _subpixel_offsets(ss: int) -> np.ndarray:
    g = (np.arange(ss) + 0.5) / ss - 0.5
    gx, gy = np.meshgrid(g, g)
    return np.column_stack([gx.ravel(), gy.ravel()])


def pixel_angular_size(camera, x_px) -> np.ndarray:
    """Largest angle (radians) between the ray of each pixel and the rays one
    pixel to the right and one pixel down: the ray footprint of a pixel."""
    x = np.asarray(x_px, dtype=float)
    r = camera.unproject(x)
    rx = camera.unproject(x + (1.0, 0.0))
    ry = camera.unproject(x + (0.0, 1.0))
    cx = np.clip(np.einsum("ij,ij->i", r, rx), -1, 1)
    cy = np.clip(np.einsum("ij,ij->i", r, ry), -1, 1)
    return np.arccos(np.minimum(cx, cy))


def _shade(scene, geom, points, normals, view_dirs):
    """Lambertian irradiance (N, 3) at hit points, and a bit mask (N,) of the
    lights each point sees (to find shadow edges)."""
    n = np.where((np.einsum("ij,ij->i", normals, view_dirs) > 0)[:, None], -normals, normals)
    E = np.tile(np.asarray(scene.ambient, dtype=float), (len(points), 1))
    seen = np.zeros(len(points), dtype=np.int64)
    for bit, light in enumerate(scene.lights):
        if isinstance(light, PointLight):
            to_light = np.asarray(light.position, dtype=float) - points
            dist = np.linalg.norm(to_light, axis=1)
            ldir = to_light / dist[:, None]
            falloff = 1.0 / dist**2
        else:
            ldir = -np.asarray(light.direction, dtype=float)
            ldir = np.tile(ldir / np.linalg.norm(ldir), (len(points), 1))
            dist = np.full(len(points), 1e6)
            falloff = np.ones(len(points))
        cos = np.einsum("ij,ij->i", n, ldir)
        lit = cos > 0
        if scene.shadows and lit.any():
            i = np.flatnonzero(lit)
            blocker, _, _, _ = geom.intersect(points[i] + 1e-4 * n[i], ldir[i], max_dist=dist[i])
            lit[i[blocker >= 0]] = False
        E += np.where(lit, cos * falloff, 0.0)[:, None] * np.asarray(light.power, dtype=float)
        seen |= lit.astype(np.int64) << bit
    return E, seen


def _trace(scene, geom, origin, dirs, footprint):
    """Radiance (N, 3) along world rays from ``origin`` and a signature (N,)
    (quad index and lights seen) that changes across geometric and shadow edges."""
    idx, dist, a, b = geom.intersect(origin, dirs)
    colour = np.zeros((len(dirs), 3))
    signature = idx.copy()
    miss = idx < 0
    if scene.sky is not None and miss.any():
        colour[miss] = scene.sky(dirs[miss])
    hit = np.flatnonzero(~miss)
    if len(hit) == 0:
        return colour, signature
    q_hit, a_hit, b_hit, d_hit = idx[hit], a[hit], b[hit], dirs[hit]
    normals = geom.normals[q_hit]
    cos_incidence = np.abs(np.einsum("ij,ij->i", normals, d_hit))
    # Isotropic footprint between the along-ray and the grazing extent.
    world_footprint = dist[hit] * footprint[hit] / np.sqrt(np.maximum(cos_incidence, 1e-3))
    albedo = np.empty((len(hit), 3))
    order = np.argsort(q_hit, kind="stable")
    bounds = np.flatnonzero(np.diff(q_hit[order])) + 1
    for m in np.split(order, bounds):
        quad = geom.quads[q_hit[m[0]]]
        lod = np.log2(np.maximum(world_footprint[m] / quad.texel_size, 1e-12))
        albedo[m] = quad.texture.sample(a_hit[m], b_hit[m], lod)
    irradiance, seen = _shade(scene, geom, origin + dist[hit, None] * d_hit, normals, d_hit)
    colour[hit] = albedo * irradiance
    signature[hit] = q_hit * (1 << len(scene.lights)) + seen
    return colour, signature


def _trace_pixels(scene, geom, camera, pose, x_px, footprint):
    """:func:`_trace` of the rays of pixels ``x_px``; those outside the
    camera's image circle are black, with signature -2."""
    ok = camera.valid(x_px)
    colour = np.zeros((len(x_px), 3))
    signature = np.full(len(x_px), -2, dtype=np.int64)
    if ok.all():
        return _trace(scene, geom, pose.center, camera.unproject(x_px) @ pose.R, footprint)
    if ok.any():
        colour[ok], signature[ok] = _trace(scene, geom, pose.center, camera.unproject(x_px[ok]) @ pose.R, footprint[ok])
    return colour, signature


def _edge_pixels(signature: np.ndarray) -> np.ndarray:
    """Pixels whose signature differs from one of their 8 neighbours."""
    s = np.pad(signature, 1, mode="edge")
    H, W = signature.shape
    edge = np.zeros((H, W), dtype=bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dy or dx:
                edge |= s[1 + dy : 1 + dy + H, 1 + dx : 1 + dx + W] != signature
    return edge


def render(scene: Scene, camera, pose: Pose, ss: int = 3, adaptive: bool = True,
           chunk_rays: int = 60_000) -> np.ndarray:
    """Linear radiance image (H, W, 3) float32.

    One ray through each pixel centre, textures filtered over the pixel's
    footprint (mip maps); then every pixel (``adaptive=False``), or only those
    on a geometric or shadow edge (their hit quad or lit lights differ from a
    neighbour's), is re-rendered as the mean of ``ss × ss`` rays on a regular
    grid inside the pixel, with textures filtered over the sub-pixel footprint.
    Pixels (and samples) outside the camera's image circle are black."""
    if ss < 1:
        raise ValueError(f"ss must be >= 1, got {ss}")
    geom = _Geometry(scene)
    W, H = camera.width, camera.height
    centers = pixel_centers(W, H)
    footprint = pixel_angular_size(camera, centers)
    out = np.zeros((H * W, 3))
    signature = np.zeros(H * W, dtype=np.int64)
    for start in range(0, len(centers), chunk_rays):
        sl = slice(start, start + chunk_rays)
        out[sl], signature[sl] = _trace_pixels(scene, geom, camera, pose, centers[sl], footprint[sl])
    if ss > 1:
        offsets = _subpixel_offsets(ss)
        edges = np.flatnonzero(_edge_pixels(signature.reshape(H, W))) if adaptive else np.arange(H * W)
        per_chunk = max(1, chunk_rays // len(offsets))
        for start in range(0, len(edges), per_chunk):
            pix = edges[start : start + per_chunk]
            samples = (centers[pix, None, :] + offsets[None]).reshape(-1, 2)
            colour, _ = _trace_pixels(scene, geom, camera, pose, samples, np.repeat(footprint[pix] / ss, len(offsets)))
            out[pix] = colour.reshape(len(pix), len(offsets), 3).mean(axis=1)
    return out.reshape(H, W, 3).astype(np.float32)


def photo(radiance, exposure: float = 1.0, vignetting: float = 0.0, noise_std: float = 0.0, rng=None,
          center=None, radius=None) -> np.ndarray:
    """8-bit RGB from linear radiance: ``exposure`` scale, radial vignetting
    ``1 - vignetting·(r / radius)⁴`` (r from ``center``, by default the image
    centre; ``radius`` by default the half diagonal, e.g. a fisheye's image
    circle instead), gamma 1/2.2 with a soft shoulder, Gaussian sensor noise of
    ``noise_std`` grey levels."""
    img = np.asarray(radiance, dtype=np.float64) * exposure
    H, W = img.shape[:2]
    if vignetting:
        y, x = np.mgrid[0:H, 0:W] + 0.5
        cx, cy = (W / 2, H / 2) if center is None else center
        r2 = ((x - cx) ** 2 + (y - cy) ** 2) / ((W / 2) ** 2 + (H / 2) ** 2 if radius is None else radius**2)
        img *= np.maximum(1.0 - vignetting * r2**2, 0.0)[:, :, None]
    img = 1.25 * img / (1.0 + 0.25 * img)  # soft highlight roll-off, 1 stays 1
    img = 255.0 * np.power(np.clip(img, 0.0, 1.0), 1.0 / 2.2)
    if noise_std:
        rng = np.random.default_rng(rng)
        img += rng.normal(0.0, noise_std, img.shape)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)
