"""Inputs and the COLMAP database: the image folder, SIFT features and
matches (pycolmap), cameras written into the database, and re-verification
of every pair with them.

Facts about pycolmap 4.2 this relies on:
- ``Database.open`` silently creates a missing file: :func:`open_database`
  checks first.
- The threaded feature extractor numbers images in completion order:
  :func:`extract_and_match` imports the images first so that ids follow the
  sorted names.
- ``geometric_verification`` skips pairs that already have inliers: we clear
  the two-view geometries before re-verifying.
- Verification uses the distortion model only for cameras with a focal
  prior (``has_prior_focal_length``).
"""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

import cv2
import numpy as np
import pycolmap

from radialinit.errors import ReconstructionError

log = logging.getLogger(__name__)

CAMERA_MODES = {
    "single": pycolmap.CameraMode.SINGLE,
    "per-folder": pycolmap.CameraMode.PER_FOLDER,
    "per-image": pycolmap.CameraMode.PER_IMAGE,
}


IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png", ".tif", ".tiff", ".bmp", ".pgm", ".ppm")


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


def two_view_geometry_options(seed: int, compute_relative_pose: bool = False) -> pycolmap.TwoViewGeometryOptions:
    """COLMAP's verification defaults with a seeded RANSAC (and, if asked, each
    pair's relative pose and median triangulation angle)."""
    opts = pycolmap.TwoViewGeometryOptions()
    opts.ransac.random_seed = seed
    opts.compute_relative_pose = compute_relative_pose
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


def reverify_pairs(database, num_threads: int = -1, seed: int = 0, cancellation_token=None,
                   compute_relative_pose: bool = False) -> int:
    """Clear every two-view geometry and verify all matched pairs again with
    the database cameras; returns the number of verified pairs.
    (COLMAP skips pairs that already have inliers, hence the clearing.)"""
    with open_database(database) as db:
        db.clear_two_view_geometries()
    pycolmap.geometric_verification(
        database,
        verifier_options=pycolmap.GeometricVerifierOptions(num_threads=num_threads),
        two_view_geometry_options=two_view_geometry_options(seed, compute_relative_pose),
        cancellation_token=cancellation_token,
    )
    with open_database(database) as db:
        return int(db.num_verified_image_pairs())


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


def write_cameras(database, cameras, prior_focal: bool = True) -> None:
    """Update the database cameras (matched by ``camera_id``), flagged as
    having a focal prior so that COLMAP's verification uses the distortion."""
    with open_database(database) as db:
        for cam in cameras:
            cam.has_prior_focal_length = prior_focal
            db.update_camera(cam)


def prepare_database(database, image_dir, image_names, camera_mode: str = "single", num_threads: int = -1,
                     seed: int = 0, source_database=None, cancellation_token=None) -> None:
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
            reverify_pairs(database, num_threads, seed, cancellation_token)
            return
        database.unlink()
    log.info("extracting and matching features of %d images ...", len(image_names))
    extract_and_match(database, image_dir, image_names, camera_mode, "SIMPLE_DIVISION", num_threads, seed,
                      cancellation_token)
    with open_database(database) as db:
        if db.num_images() < 2:
            raise ReconstructionError("COLMAP could not read at least two of the images")
        if db.num_verified_image_pairs() == 0:
            raise ReconstructionError("no image pair has enough verified matches to reconstruct")
