"""COLMAP integration: every step from images to a reconstruction that starts
from our radial-distortion two-view estimate (ARCHITECTURE.md, PYCOLMAP_NOTES.md).

The steps, each callable on its own:

1. :func:`list_images` / :func:`check_images` — the input, validated.
2. :func:`extract_and_match` — pycolmap SIFT + exhaustive matching into a
   database with ``SIMPLE_DIVISION`` cameras (k = 0, no focal prior).
3. :func:`initial_pair_candidates` — pairs with many verified matches spread
   over both images.
4. :func:`estimate_initial_pair` — our robust two-view estimate on each
   candidate (F + shared λ, F + λ1 + λ2, or E + λ with a focal prior), the
   focal length (from F or the prior), the relative pose; the best candidate.
5. :func:`write_cameras` — λ → COLMAP ``k``, cameras written with a focal
   prior (so that COLMAP's verification uses the distortion).
6. :func:`reverify_pairs` — every pair re-verified with the corrected cameras.
7. :func:`seed_reconstruction` — the initial pair registered with *our* pose
   and camera through ``IncrementalMapper``; :func:`continue_mapping` lets
   ``IncrementalPipeline`` register the rest.
8. :func:`refine_globally` — a final global bundle adjustment of f and k.

:func:`reconstruct` runs them all (or a COLMAP baseline, ``init="colmap"`` or
``"colmap-division"``) and writes ``sparse/<i>/`` and ``summary.json``
atomically.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import time
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import cv2
import numpy as np
import pycolmap
from tqdm import tqdm

from radialinit import division
from radialinit._validate import as_points, check_positive

log = logging.getLogger(__name__)

INIT_METHODS = ("radial", "colmap", "colmap-division")
ESTIMATORS = ("kernel_voting", "ransac")  # radialinit.two_view.estimate_two_view methods
CAMERA_MODES = {
    "single": pycolmap.CameraMode.SINGLE,
    "per-folder": pycolmap.CameraMode.PER_FOLDER,
    "per-image": pycolmap.CameraMode.PER_IMAGE,
}
IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png", ".tif", ".tiff", ".bmp", ".pgm", ".ppm")
INCOMPLETE_MARKER = "INCOMPLETE"
STAGING_DIR = ".staging"


class ReconstructionError(RuntimeError):
    """A failure the user can act on (bad input, too few matches, …); the CLI
    prints its message as a one-line reason."""


@dataclass
class ReconstructOptions:
    """Options of :func:`reconstruct`. ``num_threads=-1`` uses every core."""

    init: str = "radial"
    camera_mode: str = "single"
    focal_prior: float | None = None
    num_threads: int = -1
    seed: int = 0
    threshold_px: float = 1.0
    estimator: str = "kernel_voting"
    max_pair_candidates: int = 5
    min_pair_inliers: int = 100
    min_tri_angle_deg: float = 3.0
    refine_principal_point: bool = False
    show_progress: bool = True

    def check(self) -> "ReconstructOptions":
        if self.init not in INIT_METHODS:
            raise ValueError(f"init must be one of {', '.join(INIT_METHODS)}, got {self.init!r}")
        if self.camera_mode not in CAMERA_MODES:
            raise ValueError(f"camera_mode must be one of {', '.join(CAMERA_MODES)}, got {self.camera_mode!r}")
        if self.focal_prior is not None:
            check_positive(self.focal_prior, "focal_prior")
        if not isinstance(self.num_threads, int) or self.num_threads == 0 or self.num_threads < -1:
            raise ValueError(f"num_threads must be a positive integer or -1, got {self.num_threads!r}")
        if not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {self.seed!r}")
        check_positive(self.threshold_px, "threshold_px")
        if self.estimator not in ESTIMATORS:
            raise ValueError(f"estimator must be one of {', '.join(ESTIMATORS)}, got {self.estimator!r}")
        if not isinstance(self.max_pair_candidates, int) or self.max_pair_candidates < 1:
            raise ValueError(f"max_pair_candidates must be a positive integer, got {self.max_pair_candidates!r}")
        if not isinstance(self.min_pair_inliers, int) or self.min_pair_inliers < 8:
            raise ValueError(f"min_pair_inliers must be an integer >= 8, got {self.min_pair_inliers!r}")
        check_positive(self.min_tri_angle_deg, "min_tri_angle_deg")
        return self


def open_database(database):
    """``pycolmap.Database.open`` for a database that must exist (pycolmap
    would silently create an empty one)."""
    if not Path(database).is_file():
        raise ValueError(f"database {database} does not exist")
    return pycolmap.Database.open(database)


def quiet_colmap(verbose: bool = False) -> None:
    """COLMAP's glog output: errors only unless ``verbose``."""
    pycolmap.logging.minloglevel = 0 if verbose else 2
    pycolmap.logging.stderrthreshold = 0 if verbose else 2


@contextmanager
def _step(name: str, timings: dict):
    """Log a pipeline step and record its duration in ``timings``."""
    log.info("%s ...", name)
    t = time.perf_counter()
    yield
    timings[name] = round(time.perf_counter() - t, 3)
    log.debug("%s: %.2f s", name, timings[name])


# ------------------------------------------------------------------ input


def list_images(image_dir) -> list[str]:
    """Image paths relative to ``image_dir`` (recursively, sorted, '/' separated)."""
    root = Path(image_dir)
    if not root.exists():
        raise ReconstructionError(f"image folder {root} does not exist")
    if not root.is_dir():
        raise ReconstructionError(f"{root} is not a folder")
    names = sorted(
        p.relative_to(root).as_posix()
        for p in root.rglob("*")
        if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES and not p.name.startswith(".")
    )
    if not names:
        raise ReconstructionError(f"no images ({', '.join(IMAGE_SUFFIXES)}) in {root}")
    return names


def check_images(image_dir, names, camera_mode: str) -> dict[str, tuple[int, int]]:
    """``{name: (width, height)}``; refuses unreadable images, fewer than two
    images, and different sizes sharing one camera."""
    root = Path(image_dir)
    sizes = {}
    for name in names:
        img = cv2.imread(str(root / name), cv2.IMREAD_GRAYSCALE)
        if img is None or img.size == 0:
            raise ReconstructionError(f"cannot read image {root / name} (unreadable or corrupt)")
        sizes[name] = (int(img.shape[1]), int(img.shape[0]))
    if len(sizes) < 2:
        raise ReconstructionError(f"need at least two images, found {len(sizes)} in {root}")
    groups: dict[str, set] = {}
    for name, size in sizes.items():
        key = {"single": "", "per-folder": str(Path(name).parent), "per-image": name}[camera_mode]
        groups.setdefault(key, set()).add(size)
    for key, group in groups.items():
        if len(group) > 1:
            where = f"folder {key!r}" if camera_mode == "per-folder" else "the image set"
            shown = ", ".join(f"{w}x{h}" for w, h in sorted(group))
            raise ReconstructionError(
                f"images of different sizes ({shown}) in {where} cannot share one camera; "
                "use --camera-mode per-folder or per-image"
            )
    return sizes


# ------------------------------------------------------- features, matches


def two_view_geometry_options(seed: int) -> pycolmap.TwoViewGeometryOptions:
    """COLMAP's verification defaults with a seeded RANSAC."""
    opts = pycolmap.TwoViewGeometryOptions()
    opts.ransac.random_seed = seed
    return opts


def extract_and_match(
    database,
    image_dir,
    image_names,
    camera_mode: str = "single",
    camera_model: str = "SIMPLE_DIVISION",
    num_threads: int = -1,
    seed: int = 0,
    cancellation_token=None,
) -> None:
    """SIFT features of ``image_names`` and exhaustive matching (with COLMAP's
    geometric verification) into ``database``; cameras start at k = 0 and
    f = 1.2·max(w, h) without a focal prior."""
    if camera_mode not in CAMERA_MODES:
        raise ValueError(f"camera_mode must be one of {', '.join(CAMERA_MODES)}, got {camera_mode!r}")
    if not Path(image_dir).is_dir():
        raise ValueError(f"image_dir {image_dir} is not a folder")
    if isinstance(image_names, str) or not list(image_names):
        raise ValueError("image_names must be a non-empty list of image paths relative to image_dir")
    reader = pycolmap.ImageReaderOptions(camera_model=camera_model)
    # Import first: image ids then follow the sorted names. The multi-threaded
    # extractor alone numbers images in completion order, which changes the
    # pair order and with it COLMAP's results from run to run.
    pycolmap.Database.open(database).close()  # creates it
    pycolmap.import_images(database, image_dir, camera_mode=CAMERA_MODES[camera_mode],
                           image_names=list(image_names), options=reader)
    pycolmap.extract_features(
        database,
        image_dir,
        image_names=list(image_names),
        camera_mode=CAMERA_MODES[camera_mode],
        reader_options=reader,
        extraction_options=pycolmap.FeatureExtractionOptions(num_threads=num_threads),
        device=pycolmap.Device.cpu,
        cancellation_token=cancellation_token,
    )
    pycolmap.match_exhaustive(
        database,
        matching_options=pycolmap.FeatureMatchingOptions(num_threads=num_threads),
        verification_options=two_view_geometry_options(seed),
        device=pycolmap.Device.cpu,
        cancellation_token=cancellation_token,
    )


def set_camera_model(database, model: str) -> None:
    """Rewrite every camera as ``model`` (same parameter layout ``f, cx, cy, k``),
    k = 0, default focal, no prior: COLMAP's starting point for a baseline."""
    with open_database(database) as db:
        for cam in db.read_all_cameras():
            fresh = pycolmap.Camera(
                model=model,
                width=cam.width,
                height=cam.height,
                params=[1.2 * max(cam.width, cam.height), cam.width / 2.0, cam.height / 2.0, 0.0],
            )
            fresh.camera_id = cam.camera_id
            db.update_camera(fresh)


def reverify_pairs(database, num_threads: int = -1, seed: int = 0, cancellation_token=None) -> int:
    """Clear every two-view geometry and verify all matched pairs again with
    the database cameras; returns the number of verified pairs.
    (COLMAP skips pairs that already have inliers, hence the clearing.)"""
    with open_database(database) as db:
        db.clear_two_view_geometries()
    pycolmap.geometric_verification(
        database,
        verifier_options=pycolmap.GeometricVerifierOptions(num_threads=num_threads),
        two_view_geometry_options=two_view_geometry_options(seed),
        cancellation_token=cancellation_token,
    )
    with open_database(database) as db:
        return int(db.num_verified_image_pairs())


# ------------------------------------------------------------ pair choice


@dataclass(frozen=True)
class PairCandidate:
    image_id1: int
    image_id2: int
    num_matches: int
    num_verified: int
    coverage: float  # the smaller of the two images' occupied-grid fractions

    @property
    def score(self) -> float:
        return self.num_verified * self.coverage


def grid_coverage(points_px, width: int, height: int, cells: int = 8) -> float:
    """Fraction of a ``cells × cells`` grid over the image holding a point."""
    width, height = check_positive(width, "width"), check_positive(height, "height")
    if np.size(points_px) == 0:
        return 0.0
    p = as_points(points_px, "points_px")
    if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or cells < 1:
        raise ValueError(f"cells must be a positive integer, got {cells!r}")
    if len(p) == 0:
        return 0.0
    ix = np.clip((p[:, 0] / width * cells).astype(int), 0, cells - 1)
    iy = np.clip((p[:, 1] / height * cells).astype(int), 0, cells - 1)
    return len(set(zip(ix.tolist(), iy.tolist()))) / cells**2


def pair_matches(database, image_id1: int, image_id2: int, verified: bool = False):
    """Pixel correspondences ``(x1, x2)`` of a pair: all putative matches, or
    COLMAP's verified inliers."""
    with open_database(database) as db:
        if verified:
            m = db.read_two_view_geometry(image_id1, image_id2).inlier_matches
        else:
            m = db.read_matches(image_id1, image_id2)
        k1 = db.read_keypoints(image_id1)[:, :2]
        k2 = db.read_keypoints(image_id2)[:, :2]
    m = np.asarray(m, dtype=np.int64).reshape(-1, 2)
    return k1[m[:, 0]].astype(np.float64), k2[m[:, 1]].astype(np.float64)


def initial_pair_candidates(database, max_candidates: int = 5, min_num_verified: int = 100) -> list[PairCandidate]:
    """Pairs ranked by verified matches × spread over both images (best first)."""
    if isinstance(max_candidates, bool) or not isinstance(max_candidates, int) or max_candidates < 1:
        raise ValueError(f"max_candidates must be a positive integer, got {max_candidates!r}")
    with open_database(database) as db:
        images = {im.image_id: im for im in db.read_all_images()}
        cameras = {c.camera_id: c for c in db.read_all_cameras()}
        pair_ids, verified = db.read_two_view_geometry_num_inliers()
        num_matches = dict(zip(*db.read_num_matches()))
    candidates = []
    for pair_id, n in zip(pair_ids, verified):
        if n < min_num_verified:
            continue
        id1, id2 = pycolmap.pair_id_to_image_pair(pair_id)
        x1, x2 = pair_matches(database, id1, id2, verified=True)
        c1, c2 = cameras[images[id1].camera_id], cameras[images[id2].camera_id]
        coverage = min(grid_coverage(x1, c1.width, c1.height), grid_coverage(x2, c2.width, c2.height))
        candidates.append(PairCandidate(id1, id2, int(num_matches.get(pair_id, n)), int(n), coverage))
    candidates.sort(key=lambda c: (-c.score, c.image_id1, c.image_id2))
    return candidates[:max_candidates]


# ---------------------------------------------------- two-view estimation


def _density(res) -> dict | None:
    """The kernel-voting density of λ (one column per image), for the report."""
    if res.vote_density is None:
        return None
    d = np.asarray(res.vote_density, dtype=float)
    return {
        "lambda": np.asarray(res.vote_grid, dtype=float).tolist(),
        "density": (d if d.ndim == 2 else d[:, None]).tolist(),
        "peaks": [float(v) for v in (res.vote_lambda1, res.vote_lambda2) if v is not None],
    }


def _pose_from_F(res, x1_px, x2_px, f1: float, f2: float):
    """cam2_from_cam1 ``(R, t)`` from F, the focal lengths and the inliers."""
    from radialinit import _core
    from radialinit.two_view import essential_from_F

    n1, n2 = res.normalization1, res.normalization2
    E = essential_from_F(res.F, f1, f2, n1, n2)
    c1 = (x1_px - np.asarray(n1.center)) / f1
    c2 = (x2_px - np.asarray(n2.center)) / f2
    R, t, _ = _core.relative_pose_from_essential(E, c1, c2, res.colmap_k(f1, 1), res.colmap_k(f2, 2))
    return np.asarray(R), np.asarray(t).reshape(3)


def calibrated_rays(x_px, focal: float, lambda_n: float, norm: division.Normalization) -> np.ndarray:
    """Unit viewing rays ``(x_n/f_n, y_n/f_n, 1 + λ_n r_n²)`` of pixel points."""
    if not isinstance(norm, division.Normalization):
        raise ValueError(f"norm must be a radialinit.division.Normalization, got {type(norm).__name__}")
    u = division.lift(norm.normalize(x_px), lambda_n)
    f_n = check_positive(focal, "focal") / norm.scale
    rays = u / np.array([f_n, f_n, 1.0])
    return rays / np.linalg.norm(rays, axis=1, keepdims=True)


def ray_depths(rays1, rays2, R, t) -> np.ndarray:
    """Depths ``(d1, d2)`` along both rays of the point closest to them, for
    ``d2 r2 ≈ R (d1 r1) + t`` (least squares per correspondence), shape (N, 2)."""
    a = rays1 @ np.asarray(R).T  # R r1
    b = -np.asarray(rays2)
    # Normal equations of [a b] [d1 d2]^T = -t for each row.
    aa = np.einsum("ij,ij->i", a, a)
    bb = np.einsum("ij,ij->i", b, b)
    ab = np.einsum("ij,ij->i", a, b)
    at = a @ -np.asarray(t)
    bt = b @ -np.asarray(t)
    det = aa * bb - ab**2
    det = np.where(np.abs(det) < 1e-12, np.nan, det)
    return np.column_stack([(bb * at - ab * bt) / det, (aa * bt - ab * at) / det])


def triangulation_angles_deg(rays1, rays2, R, t) -> np.ndarray:
    """Angle at each triangulated point between the two viewing rays."""
    d = ray_depths(rays1, rays2, R, t)
    X1 = rays1 * d[:, :1]  # in camera 1
    c2 = -np.asarray(R).T @ np.asarray(t)
    v2 = X1 - c2
    cos = np.einsum("ij,ij->i", X1, v2) / (np.linalg.norm(X1, axis=1) * np.linalg.norm(v2, axis=1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


@dataclass
class InitialPair:
    """Our two-view estimate on the chosen initial pair (λ in normalized units,
    focal lengths in pixels, ``cam2_from_cam1`` as R, t with |t| = 1)."""

    image_id1: int
    image_id2: int
    image_names: tuple[str, str]
    model: str
    method: str
    lambda1_n: float
    lambda2_n: float
    focal1: float
    focal2: float
    focal_source: str
    R: np.ndarray
    t: np.ndarray
    num_matches: int
    num_inliers: int
    median_tri_angle_deg: float
    density: dict | None = field(default=None, repr=False)

    @property
    def cam2_from_cam1(self) -> pycolmap.Rigid3d:
        return pycolmap.Rigid3d(pycolmap.Rotation3d(self.R), self.t.reshape(3, 1))

    def to_dict(self) -> dict:
        d = asdict(self)
        d["R"] = np.asarray(self.R).tolist()
        d["t"] = np.asarray(self.t).tolist()
        d["pair"] = list(self.image_names)
        d.pop("density")
        return d


def _pair_setup(database, image_id1: int, image_id2: int):
    if image_id1 == image_id2:
        raise ValueError(f"image_id1 and image_id2 must differ, got {image_id1} twice")
    with open_database(database) as db:
        for name, image_id in (("image_id1", image_id1), ("image_id2", image_id2)):
            if not db.exists_image(image_id):
                raise ValueError(f"{name}: no image {image_id!r} in {database}")
        im1, im2 = db.read_image(image_id1), db.read_image(image_id2)
        cam1, cam2 = db.read_camera(im1.camera_id), db.read_camera(im2.camera_id)
    return im1, im2, cam1, cam2


def estimate_pair(
    database,
    image_id1: int,
    image_id2: int,
    focal_prior: float | None = None,
    threshold_px: float = 1.0,
    method: str = "kernel_voting",
    seed: int = 0,
) -> InitialPair | None:
    """Our robust two-view estimate on one pair's putative matches, or None if
    it finds nothing trustworthy. One shared camera: F + shared λ (``f_l``),
    or E + λ (``e_l``) with a focal prior; two cameras: F + λ1 + λ2
    (``f_l1l2``, with the prior's pose if given). Without a prior the focal
    length comes from F (shared-focal assumption, principal point at the image
    centre) and must lie in (0.2 s, 10 s)."""
    from radialinit.two_view import estimate_two_view, focal_from_F

    if focal_prior is not None:
        check_positive(focal_prior, "focal_prior")
    if method not in ESTIMATORS:
        raise ValueError(f"method must be one of {', '.join(ESTIMATORS)}, got {method!r}")
    im1, im2, cam1, cam2 = _pair_setup(database, image_id1, image_id2)
    x1, x2 = pair_matches(database, image_id1, image_id2)
    if len(x1) < 16:
        return None
    shared = cam1.camera_id == cam2.camera_id
    model = ("e_l" if shared else "f_l1l2") if focal_prior else ("f_l" if shared else "f_l1l2")
    size1, size2 = (cam1.width, cam1.height), (cam2.width, cam2.height)
    res = estimate_two_view(
        x1, x2, size1, size2, model=model,
        focal1=focal_prior, focal2=focal_prior,
        threshold_px=threshold_px, method=method, seed=seed,
    )
    if not res.success:
        return None
    inl = np.asarray(res.inlier_mask, dtype=bool)
    norm1, norm2 = res.normalization1, res.normalization2
    if focal_prior:
        f1 = f2 = float(focal_prior)
        source = "prior"
    else:
        f1 = f2 = focal_from_F(res.F, norm1, norm2)
        source = "fundamental"
        if not 0.2 * norm1.scale < f1 < 10.0 * norm1.scale:  # at the search bounds: F says nothing
            return None
    if res.R is not None:
        R, t = np.asarray(res.R), np.asarray(res.t).reshape(3)
    else:
        R, t = _pose_from_F(res, x1[inl], x2[inl], f1, f2)
    rays1 = calibrated_rays(x1[inl], f1, res.lambda1, norm1)
    rays2 = calibrated_rays(x2[inl], f2, res.lambda2, norm2)
    angles = triangulation_angles_deg(rays1, rays2, R, t)
    return InitialPair(
        image_id1=image_id1, image_id2=image_id2, image_names=(im1.name, im2.name),
        model=model, method=method, lambda1_n=float(res.lambda1), lambda2_n=float(res.lambda2),
        focal1=float(f1), focal2=float(f2), focal_source=source, R=R, t=t / np.linalg.norm(t),
        num_matches=len(x1), num_inliers=int(inl.sum()),
        median_tri_angle_deg=float(np.nanmedian(angles)) if len(angles) else 0.0,
        density=_density(res),
    )


def estimate_initial_pair(
    database,
    candidates,
    focal_prior: float | None = None,
    threshold_px: float = 1.0,
    method: str = "kernel_voting",
    seed: int = 0,
    min_tri_angle_deg: float = 3.0,
    min_inlier_ratio: float = 0.3,
    show_progress: bool = False,
) -> tuple[InitialPair | None, list[str]]:
    """Estimate every candidate pair; the best trustworthy one (most inliers
    among those with a median triangulation angle of at least
    ``min_tri_angle_deg`` and an inlier ratio of at least ``min_inlier_ratio``),
    and a note for each rejected candidate."""
    accepted, notes = [], []
    for cand in tqdm(candidates, desc="two-view estimation", disable=not show_progress, leave=False):
        est = estimate_pair(database, cand.image_id1, cand.image_id2, focal_prior, threshold_px, method, seed)
        label = f"pair ({cand.image_id1}, {cand.image_id2})"
        if est is None:
            notes.append(f"{label}: the estimator found no model")
        elif est.num_inliers < min_inlier_ratio * est.num_matches:
            notes.append(f"{label}: only {est.num_inliers}/{est.num_matches} inliers")
        elif not est.median_tri_angle_deg >= min_tri_angle_deg:
            notes.append(f"{label}: median triangulation angle {est.median_tri_angle_deg:.2f} deg too small")
        else:
            accepted.append(est)
            log.info(
                "%s: %d/%d inliers, lambda_n %.4f/%.4f, f %.1f px (%s), median angle %.1f deg",
                label, est.num_inliers, est.num_matches, est.lambda1_n, est.lambda2_n,
                est.focal1, est.focal_source, est.median_tri_angle_deg,
            )
    for note in notes:
        log.info("rejected %s", note)
    if not accepted:
        return None, notes
    return max(accepted, key=lambda e: (e.num_inliers, e.median_tri_angle_deg)), notes


# ---------------------------------------------------------------- cameras


def division_camera_like(camera, lambda_n: float, focal: float):
    """A ``SIMPLE_DIVISION`` camera of ``camera``'s size and id with our λ and
    focal (principal point at the image centre)."""
    return division.camera_from_lambda(
        lambda_n, focal, camera.width, camera.height, model="SIMPLE_DIVISION", camera_id=camera.camera_id
    )


def cameras_from_initial_pair(database, init: InitialPair) -> list:
    """Cameras for every database camera: the pair's own estimates, and for the
    other cameras (per-folder or per-image modes) the pair's λ_n with the focal
    scaled to their size."""
    with open_database(database) as db:
        images = {im.image_id: im for im in db.read_all_images()}
        cams = db.read_all_cameras()
    estimates = {
        images[init.image_id1].camera_id: (init.lambda1_n, init.focal1),
        images[init.image_id2].camera_id: (init.lambda2_n, init.focal2),
    }
    ref = next(c for c in cams if c.camera_id == images[init.image_id1].camera_id)
    lam_ref, f_ref = estimates[ref.camera_id]
    out = []
    for cam in cams:
        lam, f = estimates.get(cam.camera_id, (lam_ref, f_ref * max(cam.width, cam.height) / max(ref.width, ref.height)))
        out.append(division_camera_like(cam, lam, f))
    return out


def write_cameras(database, cameras, prior_focal: bool = True) -> None:
    """Update the database cameras (matched by ``camera_id``), flagged as
    having a focal prior so that COLMAP's verification uses the distortion."""
    with open_database(database) as db:
        for cam in cameras:
            cam.has_prior_focal_length = prior_focal
            db.update_camera(cam)


# ---------------------------------------------------------------- mapping


def pipeline_options(opts: ReconstructOptions, image_dir, cameras=()) -> pycolmap.IncrementalPipelineOptions:
    """COLMAP's incremental options with our threads, seed, and a bogus-camera
    threshold (``max_extra_param``) wide enough for the strongest ``k``."""
    po = pycolmap.IncrementalPipelineOptions()
    po.num_threads = opts.num_threads
    po.random_seed = opts.seed
    po.image_path = str(image_dir)
    po.ba_refine_focal_length = True
    po.ba_refine_extra_params = True
    po.ba_refine_principal_point = opts.refine_principal_point
    ks = [abs(c.params[-1]) for c in cameras]
    po.max_extra_param = max([1.0] + [2.0 * k for k in ks])
    return po


def seed_reconstruction(database, init: InitialPair, options: pycolmap.IncrementalPipelineOptions):
    """Register ``init``'s pair with *our* relative pose and the database
    cameras through ``IncrementalMapper``, triangulate, run a global BA.
    Returns ``(database_cache, reconstruction_manager)`` for
    :func:`continue_mapping`; raises ReconstructionError if nothing triangulates."""
    with open_database(database) as db:
        cache = pycolmap.DatabaseCache.create(db, pycolmap.DatabaseCacheOptions(min_num_matches=options.min_num_matches))
    manager = pycolmap.ReconstructionManager()
    rec = manager.get(manager.add())
    mapper = pycolmap.IncrementalMapper(cache)
    mapper.begin_reconstruction(rec)
    mapper_options = options.get_mapper()
    # Positional: the binding's keyword names are shifted (PYCOLMAP_NOTES.md).
    mapper.register_initial_image_pair(mapper_options, init.image_id1, init.image_id2, init.cam2_from_cam1)
    tri = options.get_triangulation()
    for image_id in (init.image_id1, init.image_id2):
        mapper.triangulate_image(tri, image_id)
    if rec.num_points3D() < 16:
        mapper.end_reconstruction(True)
        raise ReconstructionError(f"the initial pair triangulated only {rec.num_points3D()} points")
    mapper.adjust_global_bundle(mapper_options, options.get_global_bundle_adjustment())
    mapper.filter_points(mapper_options)
    mapper.end_reconstruction(False)
    return cache, manager


def continue_mapping(cache, manager, options: pycolmap.IncrementalPipelineOptions, show_progress: bool = False):
    """Let ``IncrementalPipeline`` register the remaining images into the
    seeded reconstruction (and build further models from what is left)."""
    pipeline = pycolmap.IncrementalPipeline(options, cache, manager)
    seeded = sum(manager.get(i).num_reg_images() for i in range(manager.size()))
    _run_with_progress(pipeline, cache.num_images(), show_progress, seeded)
    return _sorted_models(manager)


def colmap_mapping(database, options: pycolmap.IncrementalPipelineOptions, show_progress: bool = False):
    """COLMAP's own incremental mapping: its initial pair, pose and camera."""
    with open_database(database) as db:
        cache = pycolmap.DatabaseCache.create(db, pycolmap.DatabaseCacheOptions(min_num_matches=options.min_num_matches))
    manager = pycolmap.ReconstructionManager()
    pipeline = pycolmap.IncrementalPipeline(options, cache, manager)
    _run_with_progress(pipeline, cache.num_images(), show_progress)
    return _sorted_models(manager)


def _run_with_progress(pipeline, num_images: int, show_progress: bool, registered: int = 0) -> None:
    bar = tqdm(total=num_images, initial=registered, desc="registering images", unit="img",
               disable=not show_progress, leave=False)
    pipeline.add_callback(pycolmap.IncrementalPipelineCallback.INITIAL_IMAGE_PAIR_REG_CALLBACK, lambda: bar.update(2))
    pipeline.add_callback(pycolmap.IncrementalPipelineCallback.NEXT_IMAGE_REG_CALLBACK, lambda: bar.update(1))
    try:
        pipeline.run()
    finally:
        bar.close()


def _sorted_models(manager) -> list:
    models = [manager.get(i) for i in range(manager.size())]
    models = [m for m in models if m.num_reg_images() > 0]
    return sorted(models, key=lambda m: (-m.num_reg_images(), -m.num_points3D()))


def refine_globally(reconstruction, refine_principal_point: bool = False, num_threads: int = -1) -> None:
    """Final global bundle adjustment of poses, points, f and k (and the
    principal point if asked), to convergence."""
    ba = pycolmap.BundleAdjustmentOptions(
        refine_focal_length=True,
        refine_principal_point=refine_principal_point,
        refine_extra_params=True,
        print_summary=False,
    )
    ba.ceres.solver_options.num_threads = num_threads
    ba.ceres.solver_options.max_num_iterations = 200
    config = pycolmap.BundleAdjustmentConfig()
    for image_id in reconstruction.reg_image_ids():
        config.add_image(image_id)
    config.fix_gauge(pycolmap.BundleAdjustmentGauge.TWO_CAMS_FROM_WORLD)
    # Not pycolmap.bundle_adjustment: it resets COLMAP's log level to INFO.
    pycolmap.create_default_bundle_adjuster(ba, config, reconstruction).solve()
    reconstruction.update_point_3d_errors()


# ------------------------------------------------------ whole reconstruction


@contextmanager
def staged_output(output_dir):
    """Write into ``OUTPUT_DIR/.staging`` and publish into ``OUTPUT_DIR`` only
    on success. While running (or after an interruption) ``OUTPUT_DIR`` holds
    an ``INCOMPLETE`` marker; a rerun discards the stale staging folder."""
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    marker = out / INCOMPLETE_MARKER
    _write_atomic(marker, "radialinit has not finished writing this folder (still running or interrupted); "
                          "rerun the command to restart.\n")
    stage = out / STAGING_DIR
    shutil.rmtree(stage, ignore_errors=True)
    stage.mkdir()
    try:
        yield stage
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    _publish(stage, out)
    marker.unlink()


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _publish(stage: Path, out: Path) -> None:
    """Move every entry of ``stage`` into ``out``, replacing older ones; the
    summary last, so that its presence means the rest is in place."""
    entries = sorted(stage.iterdir(), key=lambda p: p.name == "summary.json")
    old = stage / ".old"
    old.mkdir()
    for entry in entries:
        dest = out / entry.name
        if dest.exists():
            os.replace(dest, old / entry.name)
        os.replace(entry, dest)
    shutil.rmtree(stage)


def prepare_database(database, image_dir, image_names, opts: ReconstructOptions, source_database=None,
                     cancellation_token=None) -> None:
    """A database for this run: a copy of ``source_database`` (never changed)
    if given, else fresh features and matches. A copied database keeps its
    features and matches when it has them."""
    database = Path(database)
    if source_database is not None:
        src = Path(source_database)
        if not src.is_file():
            raise ReconstructionError(f"database {src} does not exist")
        shutil.copyfile(src, database)
        with open_database(database) as db:
            has_features = db.num_images() > 0 and db.num_keypoints() > 0
            has_matches = db.num_matches() > 0
        if has_features and has_matches:
            log.info("reusing the features and matches of %s", src)
            set_camera_model(database, "SIMPLE_DIVISION")
            reverify_pairs(database, opts.num_threads, opts.seed, cancellation_token)
            return
        database.unlink()
    with _step(f"extracting and matching features of {len(image_names)} images", {}):
        extract_and_match(database, image_dir, image_names, opts.camera_mode, "SIMPLE_DIVISION",
                          opts.num_threads, opts.seed, cancellation_token)
    with open_database(database) as db:
        if db.num_images() < 2:
            raise ReconstructionError("COLMAP could not read at least two of the images")
        if db.num_verified_image_pairs() == 0:
            raise ReconstructionError("no image pair has enough verified matches to reconstruct")


@dataclass
class MethodResult:
    """What one initialisation method produced."""

    init: str
    models: list
    init_info: dict
    runtime_s: float
    density: dict | None = None  # kernel-voting density of λ on our initial pair


def map_database(database, image_dir, opts: ReconstructOptions, cancellation_token=None) -> MethodResult:
    """Run ``opts.init`` on a prepared database (which it changes: cameras,
    two-view geometries). ``radial`` falls back to COLMAP's own
    initialisation, with a warning, when our estimate finds nothing trustworthy."""
    t0 = time.perf_counter()
    if opts.init == "colmap":
        # Without a focal prior COLMAP's verification ignores the camera model
        # (PYCOLMAP_NOTES.md), so the shared verification is already its own.
        set_camera_model(database, "SIMPLE_RADIAL")
    if opts.init != "radial":
        with _step(f"incremental mapping ({opts.init})", {}):
            models = colmap_mapping(database, pipeline_options(opts, image_dir), opts.show_progress)
        return MethodResult(opts.init, models, {"method": opts.init, "fallback": None}, time.perf_counter() - t0)
    models, info, density = _radial_mapping(database, image_dir, opts, cancellation_token)
    return MethodResult("radial", models, info, time.perf_counter() - t0, density)


def _radial_mapping(database, image_dir, opts: ReconstructOptions, cancellation_token):
    timings: dict = {}
    info = {"method": "radial", "timings_s": timings}
    with _step("choosing initial-pair candidates", timings):
        candidates = initial_pair_candidates(database, opts.max_pair_candidates, opts.min_pair_inliers)
    with _step("two-view estimation", timings):
        init, notes = estimate_initial_pair(
            database, candidates, opts.focal_prior, opts.threshold_px, opts.estimator, opts.seed,
            min_tri_angle_deg=opts.min_tri_angle_deg, show_progress=opts.show_progress,
        )
    info.update(candidates=[asdict(c) for c in candidates], rejected=notes)
    if init is None:
        reason = "no trustworthy two-view estimate" + (f" ({notes[0]})" if notes else " (no candidate pair)")
        return _fallback(database, image_dir, opts, info, reason, cameras_written=False)
    info.update(init.to_dict())
    with _step("re-verifying every pair with the estimated camera", timings):
        cams = cameras_from_initial_pair(database, init)
        write_cameras(database, cams)
        reverify_pairs(database, opts.num_threads, opts.seed, cancellation_token)
    po = pipeline_options(opts, image_dir, cams)
    with _step("seeding the reconstruction with our pair, pose and camera", timings):
        try:
            cache, manager = seed_reconstruction(database, init, po)
        except ReconstructionError as e:
            return _fallback(database, image_dir, opts, info, f"seeding failed: {e}")
    with _step("incremental mapping", timings):
        models = continue_mapping(cache, manager, po, opts.show_progress)
    if not models:
        return _fallback(database, image_dir, opts, info, "mapping from our initial pair registered nothing")
    with _step("global bundle adjustment", timings):
        for rec in models:
            refine_globally(rec, opts.refine_principal_point, opts.num_threads)
    info["fallback"] = None
    return models, info, init.density


def _fallback(database, image_dir, opts: ReconstructOptions, info: dict, reason: str, cameras_written=True):
    log.warning("falling back to COLMAP's default initialisation: %s", reason)
    if cameras_written:
        set_camera_model(database, "SIMPLE_DIVISION")
        reverify_pairs(database, opts.num_threads, opts.seed)
    info["fallback"] = reason
    return colmap_mapping(database, pipeline_options(opts, image_dir), opts.show_progress), info, None


def summarize(result: MethodResult, num_images: int, runtime_s: float) -> dict:
    """The ``summary.json`` content of one reconstruction."""
    from radialinit.report import camera_dict, reconstruction_stats

    best = result.models[0] if result.models else None
    stats = reconstruction_stats(best) if best is not None else {
        "num_registered_images": 0, "num_points3D": 0, "num_observations": 0,
        "mean_reprojection_error_px": None, "mean_track_length": None,
    }
    return {
        "num_images": int(num_images),
        **stats,
        "num_models": len(result.models),
        "models": [reconstruction_stats(m) for m in result.models],
        "cameras": [camera_dict(c) for c in best.cameras.values()] if best is not None else [],
        "init": result.init_info,
        "runtime_s": float(runtime_s),
        "mapping_runtime_s": float(result.runtime_s),
    }


def write_models(models, sparse_dir) -> None:
    """``sparse_dir/0``, ``1``, … (COLMAP binary), largest model first."""
    for i, rec in enumerate(models):
        d = Path(sparse_dir) / str(i)
        d.mkdir(parents=True)
        rec.write_binary(str(d))


def write_result(stage, result: MethodResult, num_images: int, runtime_s: float) -> dict:
    write_models(result.models, Path(stage) / "sparse")
    summary = summarize(result, num_images, runtime_s)
    (Path(stage) / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def _check_paths(image_dir, output_dir) -> None:
    if Path(output_dir).resolve() == Path(image_dir).resolve():
        raise ReconstructionError("OUTPUT_DIR must not be the image folder")


def reconstruct(image_dir, output_dir, options: ReconstructOptions | None = None, database=None,
                cancellation_token=None) -> dict:
    """Images → ``output_dir/{database.db, sparse/<i>/, summary.json}``.
    Returns the summary. The images and a given ``database`` are only read."""
    opts = (options or ReconstructOptions()).check()
    t0 = time.perf_counter()
    _check_paths(image_dir, output_dir)
    names = list_images(image_dir)
    check_images(image_dir, names, opts.camera_mode)
    with staged_output(output_dir) as stage:
        db = stage / "database.db"
        prepare_database(db, image_dir, names, opts, database, cancellation_token)
        result = map_database(db, image_dir, opts, cancellation_token)
        if not result.models:
            raise ReconstructionError(f"--init {opts.init}: no image pair could initialise a model "
                                      "(too few matches or too little parallax)")
        summary = write_result(stage, result, len(names), time.perf_counter() - t0)
    return summary


def compare(image_dir, output_dir, options: ReconstructOptions | None = None, ground_truth=None, database=None,
            cancellation_token=None) -> dict:
    """Our initialisation and both COLMAP baselines on the same features:
    ``output_dir/<method>/{database.db, sparse/, summary.json}``, and
    ``report.html`` / ``report.json`` (with ground-truth errors if
    ``ground_truth`` names a COLMAP model). Returns the report."""
    from radialinit.report import write_report

    opts = (options or ReconstructOptions()).check()
    t0 = time.perf_counter()
    _check_paths(image_dir, output_dir)
    names = list_images(image_dir)
    check_images(image_dir, names, opts.camera_mode)
    gt = _read_ground_truth(ground_truth) if ground_truth is not None else None
    with staged_output(output_dir) as stage:
        shared_db = stage / "database.db"
        prepare_database(shared_db, image_dir, names, opts, database, cancellation_token)
        features_s = time.perf_counter() - t0
        methods = {}
        for init in INIT_METHODS:
            log.info("%s ...", init)
            sub = stage / init
            sub.mkdir()
            shutil.copyfile(shared_db, sub / "database.db")
            result = map_database(sub / "database.db", image_dir, replace(opts, init=init), cancellation_token)
            summary = write_result(sub, result, len(names), features_s + result.runtime_s)
            summary["features_runtime_s"] = features_s
            methods[init] = (result.models, summary, result.density)
        report = write_report(stage, image_dir, methods, gt)
    return report


def _read_ground_truth(path):
    p = Path(path)
    if not p.is_dir() or not any((p / f).exists() for f in ("images.txt", "images.bin")):
        raise ReconstructionError(f"ground truth {p} is not a COLMAP model folder (cameras/images .txt or .bin)")
    try:
        return pycolmap.Reconstruction(str(p))
    except Exception as e:
        raise ReconstructionError(f"cannot read ground truth {p}: {e}") from None
