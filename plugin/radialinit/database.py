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

import functools
import logging
import re
import shutil
import sqlite3
import tempfile
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import quote

import cv2
import numpy as np
import pycolmap

from radialinit.errors import ReconstructionError
from radialinit.progress import DatabaseBar

log = logging.getLogger(__name__)

CAMERA_MODES = {
    "single": pycolmap.CameraMode.SINGLE,
    "per-folder": pycolmap.CameraMode.PER_FOLDER,
    "per-image": pycolmap.CameraMode.PER_IMAGE,
}


IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png", ".tif", ".tiff", ".bmp", ".pgm", ".ppm")


def open_database(database):
    """``pycolmap.Database.open`` for a database that must exist (pycolmap
    would silently create an empty one).

    Parameters
    ----------
    database : str or Path
        An existing COLMAP database.

    Returns
    -------
    pycolmap.Database
        Open; use it as a context manager to close it.

    Raises
    ------
    ValueError
        If ``database`` is not a file.
    """
    if not Path(database).is_file():
        raise ValueError(f"database {database} does not exist")
    return pycolmap.Database.open(database)


def quiet_colmap(verbose: bool = False) -> None:
    """COLMAP's glog output: errors only unless ``verbose``.

    Parameters
    ----------
    verbose : bool, optional
        Show COLMAP's whole log (INFO and up).
    """
    pycolmap.logging.minloglevel = 0 if verbose else 2
    pycolmap.logging.stderrthreshold = 0 if verbose else 2


def list_images(image_dir) -> list[str]:
    """The images of a folder, as COLMAP names them.

    Parameters
    ----------
    image_dir : str or Path
        The image folder; searched recursively. Files whose suffix is one of
        ``IMAGE_SUFFIXES`` (any case) count, hidden files do not.

    Returns
    -------
    list of str
        Paths relative to ``image_dir``, '/' separated, sorted.

    Raises
    ------
    ReconstructionError
        If the folder does not exist, is not a folder, or holds no image.
    """
    root = Path(image_dir)
    if not root.exists():
        raise ReconstructionError(f"image folder {root} does not exist")
    if not root.is_dir():
        raise ReconstructionError(f"{root} is not a folder")
    try:
        names = sorted(
            p.relative_to(root).as_posix()
            for p in root.rglob("*")
            if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES and not p.name.startswith(".")
        )
    except OSError as e:
        raise ReconstructionError(f"cannot list the image folder {root}: {e.strerror or e}") from None
    if not names:
        raise ReconstructionError(f"no images ({', '.join(IMAGE_SUFFIXES)}) in {root}")
    return names


def _camera_key(name: str, camera_mode: str) -> str:
    """The camera an image belongs to under ``camera_mode``: '' (one for
    all), its folder, or its own name."""
    return {"single": "", "per-folder": Path(name).parent.as_posix(), "per-image": name}[camera_mode]


def check_images(image_dir, names, camera_mode: str, skip_unreadable: bool = False) -> dict[str, tuple[int, int]]:
    """Read every image once: its size, and whether it can be used at all.

    Parameters
    ----------
    image_dir : str or Path
        The image folder.
    names : list of str
        Image paths relative to ``image_dir`` (as from :func:`list_images`).
    camera_mode : {"single", "per-folder", "per-image"}
        How images share cameras; images sharing one camera must have one size.
    skip_unreadable : bool, optional
        Warn about each image that cannot be read and go on without it (as
        COLMAP's feature extractor does) instead of refusing the run.

    Returns
    -------
    dict
        ``{name: (width, height)}`` of the readable images, in the order of
        ``names``.

    Raises
    ------
    ReconstructionError
        An unreadable image (unless ``skip_unreadable``), fewer than two
        readable images, or different sizes that would share one camera.
    """
    root = Path(image_dir)
    sizes = {}
    skipped = []
    for name in names:
        img = cv2.imread(str(root / name), cv2.IMREAD_GRAYSCALE)
        if img is None or img.size == 0:
            if not skip_unreadable:
                raise ReconstructionError(f"cannot read image {root / name} (unreadable or corrupt); "
                                          "remove it, or rerun with --skip-unreadable to skip such images")
            log.warning("skipping unreadable image %s", name)
            skipped.append(name)
            continue
        sizes[name] = (int(img.shape[1]), int(img.shape[0]))
    if len(sizes) < 2:
        also = f" ({len(skipped)} unreadable skipped)" if skipped else ""
        raise ReconstructionError(f"need at least two images, found {len(sizes)} readable in {root}{also}")
    groups: dict[str, set] = {}
    for name, size in sizes.items():
        groups.setdefault(_camera_key(name, camera_mode), set()).add(size)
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
    """COLMAP's verification defaults with a seeded RANSAC.

    Parameters
    ----------
    seed : int
        RANSAC seed.
    compute_relative_pose : bool, optional
        Also store each pair's relative pose and median triangulation angle.

    Returns
    -------
    pycolmap.TwoViewGeometryOptions
    """
    opts = pycolmap.TwoViewGeometryOptions()
    opts.ransac.random_seed = seed
    opts.compute_relative_pose = compute_relative_pose
    return opts


def _log_counts(database, phase: str, seconds: float) -> dict:
    """Log what a COLMAP phase left in ``database`` (pycolmap gives these
    calls no progress callback, so each phase says what it did when done):
    images, keypoints, matched and verified pairs. Returns the counts."""
    with open_database(database) as db:
        counts = {"images": int(db.num_images()), "keypoints": int(db.num_keypoints()),
                  "matched_pairs": int(db.num_matched_image_pairs()),
                  "verified_pairs": int(db.num_verified_image_pairs())}
    what = {"feature extraction": f"{counts['keypoints']} keypoints in {counts['images']} images",
            "matching": f"{counts['matched_pairs']} matched pairs, {counts['verified_pairs']} verified",
            "verification": f"{counts['verified_pairs']} of {counts['matched_pairs']} matched pairs verified"}
    log.info("%s done in %.1f s: %s", phase, seconds, what.get(phase.split(" (")[0], str(counts)))
    return counts


# ------------------------------------------------------- SIFT and matching

MATCHERS = ("exhaustive", "sequential", "vocabtree", "spatial")
_SEQUENTIAL = pycolmap.SequentialPairingOptions()
_EXTRACTION = pycolmap.FeatureExtractionOptions()


@functools.lru_cache(maxsize=8)
def _vocab_tree_problem(path: str, mtime_ns: int, size: int) -> str | None:
    """Why pycolmap cannot read the vocabulary tree ``path`` (None if it can),
    once per version of the file. Read here, in the calling thread: the
    matchers read it in a worker thread, where pycolmap's error aborts the
    whole process."""
    try:
        pycolmap.VisualIndex.read(path)
    except (ValueError, RuntimeError) as e:
        return re.sub(r"^\[[^]]*\] ", "", " ".join(str(e).split()))  # without pycolmap's source location
    return None


def _positive_int_or_none(value, name: str) -> None:
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
        raise ValueError(f"{name} must be a positive integer, got {value!r}")


@dataclass
class FeatureOptions:
    """SIFT extraction and matching of a run (pycolmap's extractors and
    matchers; every field left at None keeps pycolmap's default).

    Attributes
    ----------
    matcher : {"exhaustive", "sequential", "vocabtree", "spatial"}
        Which pairs are matched: all of them (``pycolmap.match_exhaustive``,
        the default); each image with its next ones in the order of the image
        names (``match_sequential``, for video); each image with the images
        most similar to it under a vocabulary tree (``match_vocabtree``,
        needs ``vocab_tree``); each image with its neighbours by position
        prior (``match_spatial``, needs GPS in the images' EXIF or pose
        priors in the database).
    sequential_overlap : int or None
        ``matcher="sequential"``: how many later images each image is matched
        with. pycolmap's default (10) pairs image i with i + 1, i + 2, i + 4,
        …, i + 2^(overlap-1) (its ``quadratic_overlap``).
    loop_detection : bool
        ``matcher="sequential"``: also match every 10th image with its most
        similar images under the vocabulary tree ``vocab_tree``.
    vocab_tree : str or Path or None
        A COLMAP vocabulary tree file (``matcher="vocabtree"`` or
        ``loop_detection``).
    gpu : bool
        Extract and match on the GPU; needs a pycolmap built with CUDA
        (``pycolmap.has_cuda``), refused otherwise.
    max_image_size : int or None
        Images are scaled down to at most this many pixels on their longer
        side for SIFT (keypoints are given in the original pixels);
        pycolmap's default 3200.
    max_num_features : int or None
        At most this many SIFT features per image; pycolmap's default 8192.
    """

    matcher: str = "exhaustive"
    sequential_overlap: int | None = None
    loop_detection: bool = False
    vocab_tree: str | Path | None = None
    gpu: bool = False
    max_image_size: int | None = None
    max_num_features: int | None = None

    def check(self) -> "FeatureOptions":
        """Validate every field; returns ``self``. Raises ValueError naming
        the field and its command-line option."""
        if self.matcher not in MATCHERS:
            raise ValueError(f"matcher (--matcher) must be one of {', '.join(MATCHERS)}, got {self.matcher!r}")
        _positive_int_or_none(self.sequential_overlap, "sequential_overlap (--sequential-overlap)")
        _positive_int_or_none(self.max_image_size, "max_image_size (--max-image-size)")
        _positive_int_or_none(self.max_num_features, "max_num_features (--max-num-features)")
        for name in ("loop_detection", "gpu"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if self.matcher != "sequential" and (self.sequential_overlap is not None or self.loop_detection):
            what = "sequential_overlap (--sequential-overlap)" if self.sequential_overlap is not None \
                else "loop_detection (--loop-detection)"
            raise ValueError(f"{what} applies to matcher 'sequential' only, not {self.matcher!r}")
        self._check_vocab_tree()
        if self.gpu and not pycolmap.has_cuda:
            raise ValueError("gpu (--gpu): this pycolmap was built without CUDA (pycolmap.has_cuda is False); "
                             "leave out --gpu to run on the CPU")
        return self

    def _check_vocab_tree(self) -> None:
        needs_tree = self.matcher == "vocabtree" or self.loop_detection
        if needs_tree and self.vocab_tree is None:
            why = "matcher 'vocabtree'" if self.matcher == "vocabtree" else "loop_detection (--loop-detection)"
            raise ValueError(f"{why} needs a vocabulary tree file: give vocab_tree (--vocab-tree PATH)")
        if self.vocab_tree is None:
            return
        if not needs_tree:
            raise ValueError("vocab_tree (--vocab-tree) is used only by matcher 'vocabtree' and by "
                             "loop_detection (--loop-detection)")
        path = Path(self.vocab_tree)
        if not path.is_file():
            raise ValueError(f"vocab_tree (--vocab-tree) {self.vocab_tree} is not a file")
        problem = _vocab_tree_problem(str(path.resolve()), path.stat().st_mtime_ns, path.stat().st_size)
        if problem:
            raise ValueError(f"vocab_tree (--vocab-tree) {self.vocab_tree} is not a vocabulary tree that "
                             f"pycolmap {pycolmap.__version__} can read: {problem}")

    @property
    def device(self) -> pycolmap.Device:
        return pycolmap.Device.cuda if self.gpu else pycolmap.Device.cpu

    def extraction_options(self, num_threads: int) -> pycolmap.FeatureExtractionOptions:
        """pycolmap's SIFT extraction options for these fields."""
        opts = pycolmap.FeatureExtractionOptions(num_threads=num_threads, use_gpu=self.gpu)
        if self.max_image_size is not None:
            opts.max_image_size = self.max_image_size
        if self.max_num_features is not None:
            opts.sift.max_num_features = self.max_num_features
        return opts

    def matching_options(self, num_threads: int) -> pycolmap.FeatureMatchingOptions:
        return pycolmap.FeatureMatchingOptions(num_threads=num_threads, use_gpu=self.gpu)

    def pairing_options(self, num_threads: int):
        """pycolmap's pairing options of ``matcher``."""
        if self.matcher == "exhaustive":
            return pycolmap.ExhaustivePairingOptions()
        if self.matcher == "sequential":
            opts = pycolmap.SequentialPairingOptions(num_threads=num_threads, loop_detection=self.loop_detection)
            if self.sequential_overlap is not None:
                opts.overlap = self.sequential_overlap
            if self.loop_detection:
                opts.vocab_tree_path = str(self.vocab_tree)
            return opts
        if self.matcher == "vocabtree":
            return pycolmap.VocabTreePairingOptions(num_threads=num_threads, vocab_tree_path=str(self.vocab_tree))
        return pycolmap.SpatialPairingOptions(num_threads=num_threads)

    def to_dict(self) -> dict:
        """The effective options (pycolmap's defaults filled in), for ``summary.json``."""
        sequential = self.matcher == "sequential"
        return {
            "matcher": self.matcher,
            "sequential_overlap": (self.sequential_overlap or _SEQUENTIAL.overlap) if sequential else None,
            "quadratic_overlap": _SEQUENTIAL.quadratic_overlap if sequential else None,
            "loop_detection": self.loop_detection,
            "vocab_tree": str(self.vocab_tree) if self.vocab_tree is not None else None,
            "gpu": self.gpu,
            "max_image_size": self.max_image_size or _EXTRACTION.eff_max_image_size(),
            "max_num_features": self.max_num_features or _EXTRACTION.sift.max_num_features,
        }


def expected_pairs(names, features: FeatureOptions, num_with_priors: int | None = None) -> int:
    """How many pairs ``features.matcher`` will match among the images
    ``names``: exact for exhaustive and for sequential without loop detection
    (images in name order; a rig's frames can add pairs), an upper bound
    otherwise (loop detection, vocabulary tree, spatial neighbours).

    Parameters
    ----------
    names : list of str
        The database's image names.
    features : FeatureOptions
    num_with_priors : int, optional
        Spatial: the images with a position prior (default: all).

    Returns
    -------
    int
    """
    n = len(names)
    everything = n * (n - 1) // 2
    if features.matcher == "exhaustive":
        return everything
    if features.matcher == "sequential":
        overlap = features.sequential_overlap or _SEQUENTIAL.overlap
        steps = {2 ** k for k in range(overlap)} if _SEQUENTIAL.quadratic_overlap else set(range(1, overlap + 1))
        pairs = sum(max(n - d, 0) for d in steps)
        if features.loop_detection:
            queries = -(-n // _SEQUENTIAL.loop_detection_period)
            pairs += queries * min(_SEQUENTIAL.loop_detection_num_images, n - 1)
        return min(pairs, everything)
    if features.matcher == "vocabtree":
        return min(n * min(pycolmap.VocabTreePairingOptions().num_images, n - 1), everything)
    m = n if num_with_priors is None else num_with_priors
    return min(m * min(pycolmap.SpatialPairingOptions().max_num_neighbors, max(m - 1, 0)), m * (m - 1) // 2)


def num_position_priors(database) -> int:
    """Images of ``database`` with a usable position prior (what
    ``match_spatial`` pairs by): finite and not all zero.

    Parameters
    ----------
    database : str or Path
        The database to count in (only read).

    Returns
    -------
    int
    """
    con = _sqlite_readonly(Path(database))
    try:
        if not con.execute("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'pose_priors'").fetchone():
            return 0
        blobs = [r[0] for r in con.execute("SELECT position FROM pose_priors")]
    finally:
        con.close()
    positions = [np.frombuffer(b, dtype="<f8") for b in blobs if b is not None and len(b) == 24]
    return sum(1 for p in positions if np.all(np.isfinite(p)) and np.any(p != 0))


def check_spatial_priors(database, features: FeatureOptions) -> int | None:
    """For ``matcher="spatial"``: the number of images with position priors,
    refused when there are none (None for the other matchers).

    Parameters
    ----------
    database : str or Path
        An existing COLMAP database.
    features : FeatureOptions

    Returns
    -------
    int or None

    Raises
    ------
    ReconstructionError
        Spatial matching and no position prior in ``database``.
    """
    if features.matcher != "spatial":
        return None
    n = num_position_priors(database)
    if n == 0:
        raise ReconstructionError("--matcher spatial needs position priors (GPS in the images' EXIF, or pose "
                                  "priors in the --database), but none of the images has one; "
                                  "use another --matcher")
    return n


def check_matcher_inputs(image_dir, image_names, features: FeatureOptions, source_database=None) -> None:
    """Before a run writes anything: the position priors that spatial matching
    needs, from ``source_database`` if it has no matches of its own (its
    matches are used otherwise), or from the images' EXIF (imported into a
    temporary database).

    Parameters
    ----------
    image_dir : str or Path
        The image folder.
    image_names : list of str
        The run's images, relative to ``image_dir``.
    features : FeatureOptions
    source_database : str or Path, optional
        The ``--database`` to reuse.

    Raises
    ------
    ReconstructionError
        Spatial matching and no position prior.
    """
    if features.matcher != "spatial":
        return
    if source_database is not None:
        if inspect_database(source_database).num_matched_pairs == 0:
            check_spatial_priors(source_database, features)
        return
    with tempfile.TemporaryDirectory(prefix="radialinit-priors-") as tmp:
        probe = Path(tmp) / "probe.db"
        pycolmap.Database.open(probe).close()
        pycolmap.import_images(probe, image_dir, image_names=list(image_names))
        check_spatial_priors(probe, features)


def extract_and_match(
    database,
    image_dir,
    image_names,
    camera_mode: str = "single",
    camera_model: str = "SIMPLE_DIVISION",
    num_threads: int = -1,
    seed: int = 0,
    cancellation_token=None,
    features: FeatureOptions | None = None,
    show_progress: bool = False,
) -> dict:
    """SIFT features of ``image_names`` and matching (with COLMAP's geometric
    verification) into ``database``; cameras start at k = 0 and
    f = 1.2·max(w, h) without a focal prior. Images are imported first so
    that their ids follow the order of ``image_names``.

    Parameters
    ----------
    database : str or Path
        The database to write (created if missing).
    image_dir : str or Path
        The image folder.
    image_names : list of str
        Images relative to ``image_dir``.
    camera_mode : {"single", "per-folder", "per-image"}, optional
        One camera for all images, one per sub-folder, or one per image.
    camera_model : str, optional
        COLMAP camera model of the new cameras.
    num_threads : int, optional
        Threads of extraction and matching (-1: all cores).
    seed : int, optional
        Seed of the verification RANSAC.
    cancellation_token : pycolmap.CancellationToken, optional
        Stops the COLMAP calls when cancelled.
    features : FeatureOptions, optional
        The SIFT options and the matcher (default: exhaustive matching).
    show_progress : bool, optional
        Progress bars of extraction and matching.

    Returns
    -------
    dict
        What ``summary.json`` records as ``features``
        (:meth:`FeatureOptions.to_dict`, the images extracted and the pairs
        matched and verified).

    Raises
    ------
    ReconstructionError
        Spatial matching of images without position priors.
    """
    features = (features or FeatureOptions()).check()
    if camera_mode not in CAMERA_MODES:
        raise ValueError(f"camera_mode must be one of {', '.join(CAMERA_MODES)}, got {camera_mode!r}")
    if not Path(image_dir).is_dir():
        raise ValueError(f"image_dir {image_dir} is not a folder")
    if isinstance(image_names, str) or not list(image_names):
        raise ValueError("image_names must be a non-empty list of image paths relative to image_dir")
    image_names = list(image_names)
    reader = pycolmap.ImageReaderOptions(camera_model=camera_model)
    # Import first: image ids then follow the sorted names. The multi-threaded
    # extractor alone numbers images in completion order, which changes the
    # pair order and with it COLMAP's results from run to run.
    pycolmap.Database.open(database).close()  # creates it
    pycolmap.import_images(database, image_dir, camera_mode=CAMERA_MODES[camera_mode],
                           image_names=image_names, options=reader)
    check_spatial_priors(database, features)  # the import read the images' GPS
    _extract(database, image_dir, image_names, camera_mode, reader, num_threads, cancellation_token, features,
             show_progress)
    matched = match_features(database, num_threads, seed, cancellation_token, features, show_progress)
    return {**features.to_dict(), "num_images_extracted": len(image_names), "matched": True, **matched}


def _extract(database, image_dir, image_names, camera_mode, reader, num_threads, cancellation_token,
             features: FeatureOptions, show_progress: bool) -> None:
    t = time.perf_counter()
    with DatabaseBar(database, "keypoints", len(image_names), "extracting features", "img", show_progress):
        pycolmap.extract_features(
            database,
            image_dir,
            image_names=list(image_names),
            camera_mode=CAMERA_MODES[camera_mode],
            reader_options=reader,
            extraction_options=features.extraction_options(num_threads),
            device=features.device,
            cancellation_token=cancellation_token,
        )
    _log_counts(database, "feature extraction", time.perf_counter() - t)


_MATCH = {"exhaustive": pycolmap.match_exhaustive, "sequential": pycolmap.match_sequential,
          "vocabtree": pycolmap.match_vocabtree, "spatial": pycolmap.match_spatial}


def match_features(database, num_threads: int = -1, seed: int = 0, cancellation_token=None,
                   features: FeatureOptions | None = None, show_progress: bool = False) -> dict:
    """Match the image pairs that ``features.matcher`` chooses, with COLMAP's
    geometric verification (that of :func:`extract_and_match` too). Pairs
    that already have matches are skipped by COLMAP.

    Parameters
    ----------
    database : str or Path
        A database with features.
    num_threads : int, optional
        Matching threads (-1: all cores).
    seed : int, optional
        Seed of the verification RANSAC.
    cancellation_token : pycolmap.CancellationToken, optional
        Stops matching when cancelled.
    features : FeatureOptions, optional
        The matcher and its options (default: exhaustive).
    show_progress : bool, optional
        A bar of the pairs matched.

    Returns
    -------
    dict
        ``num_matched_pairs``, ``num_verified_pairs`` (in the whole
        database) and ``matching_runtime_s``.

    Raises
    ------
    ReconstructionError
        Spatial matching without position priors.
    """
    features = (features or FeatureOptions()).check()
    contents = inspect_database(database)
    total = max(expected_pairs(contents.names, features, check_spatial_priors(database, features))
                - contents.num_matched_pairs, 0)
    exact = features.matcher == "exhaustive" or (features.matcher == "sequential" and not features.loop_detection)
    log.info("matching %s%d image pairs (%s) ...", "" if exact else "up to ", total, features.matcher)
    t = time.perf_counter()
    with DatabaseBar(database, "matches", total, f"matching ({features.matcher})", "pair", show_progress):
        _MATCH[features.matcher](
            database,
            matching_options=features.matching_options(num_threads),
            pairing_options=features.pairing_options(num_threads),
            verification_options=two_view_geometry_options(seed),
            device=features.device,
            cancellation_token=cancellation_token,
        )
    seconds = time.perf_counter() - t
    counts = _log_counts(database, "matching", seconds)
    return {"num_matched_pairs": counts["matched_pairs"], "num_verified_pairs": counts["verified_pairs"],
            "matching_runtime_s": round(seconds, 3)}


def set_camera_model(database, model: str) -> None:
    """Rewrite every camera as ``model`` with k = 0, f = 1.2·max(w, h), the
    principal point at the image centre and no focal prior: COLMAP's starting
    point for a baseline. Camera ids are kept.

    Parameters
    ----------
    database : str or Path
        An existing database; changed in place.
    model : str
        A COLMAP model with the parameter layout ``f, cx, cy, k``
        (``SIMPLE_DIVISION``, ``SIMPLE_RADIAL``).
    """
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
                   compute_relative_pose: bool = False, show_progress: bool = False) -> int:
    """Clear every two-view geometry and verify all matched pairs again with
    the database cameras (COLMAP skips pairs that already have inliers, hence
    the clearing). COLMAP uses a camera's distortion in the verification only
    if the camera has a focal prior.

    Parameters
    ----------
    database : str or Path
        An existing database with matches; changed in place.
    num_threads : int, optional
        Verification threads (-1: all cores).
    seed : int, optional
        RANSAC seed.
    cancellation_token : pycolmap.CancellationToken, optional
        Stops the verification when cancelled.
    compute_relative_pose : bool, optional
        Also store each pair's relative pose and median triangulation angle.
    show_progress : bool, optional
        A bar of the pairs verified.

    Returns
    -------
    int
        The number of verified pairs.
    """
    with open_database(database) as db:
        db.clear_two_view_geometries()
        matched = db.num_matched_image_pairs()
    log.info("re-verifying %d matched pairs with the database cameras ...", matched)
    t = time.perf_counter()
    with DatabaseBar(database, "two_view_geometries", matched, "re-verifying pairs", "pair", show_progress):
        pycolmap.geometric_verification(
            database,
            verifier_options=pycolmap.GeometricVerifierOptions(num_threads=num_threads),
            two_view_geometry_options=two_view_geometry_options(seed, compute_relative_pose),
            cancellation_token=cancellation_token,
        )
    return _log_counts(database, "verification", time.perf_counter() - t)["verified_pairs"]


def pair_matches(database, image_id1: int, image_id2: int, verified: bool = False):
    """Pixel correspondences of an image pair.

    Parameters
    ----------
    database : str or Path
        An existing database.
    image_id1, image_id2 : int
        Database image ids.
    verified : bool, optional
        COLMAP's verified inliers instead of all putative matches.

    Returns
    -------
    x1, x2 : ndarray, shape (N, 2)
        Keypoint positions in pixels (COLMAP convention: the centre of the
        first pixel is (0.5, 0.5)), row i of ``x1`` matching row i of ``x2``.
    """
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
    """Update the database cameras, flagged as having a focal prior so that
    COLMAP's verification uses their distortion.

    Parameters
    ----------
    database : str or Path
        An existing database; changed in place.
    cameras : iterable of pycolmap.Camera
        Matched to the database cameras by ``camera_id``; their
        ``has_prior_focal_length`` is set to ``prior_focal``.
    prior_focal : bool, optional
        The flag written.
    """
    with open_database(database) as db:
        for cam in cameras:
            cam.has_prior_focal_length = prior_focal
            db.update_camera(cam)


# ------------------------------------------------------- a given database

REQUIRED_TABLES = ("cameras", "images", "keypoints", "descriptors", "matches", "two_view_geometries")
_CAMERA_SENSOR = int(pycolmap.SensorType.CAMERA.value)
_SHOWN = 3  # names shown in a mismatch message


@dataclass
class DatabaseContents:
    """What :func:`inspect_database` read from a COLMAP database (read-only).

    Attributes
    ----------
    path : Path
        The database file.
    images : dict
        ``{image_id: (name, camera_id)}``.
    cameras : dict
        ``{camera_id: (model_name, width, height)}``.
    images_with_features : set of int
        Ids of the images with keypoints.
    num_matched_pairs : int
        Image pairs with (putative) matches.
    has_rigs : bool
        Whether the database defines multi-camera rigs or frames of several
        images (which :func:`apply_camera_mode` cannot regroup).
    """

    path: Path
    images: dict
    cameras: dict
    images_with_features: set
    num_matched_pairs: int
    has_rigs: bool

    @property
    def names(self) -> list[str]:
        return [name for name, _ in self.images.values()]

    def describe_cameras(self) -> str:
        """E.g. ``"3 SIMPLE_RADIAL cameras"``."""
        models = Counter(model for model, _, _ in self.cameras.values())
        return ", ".join(f"{n} {m} camera{'s' if n > 1 else ''}" for m, n in sorted(models.items()))


def _sqlite_readonly(path: Path) -> sqlite3.Connection:
    """A read-only connection that leaves no trace: COLMAP databases use WAL
    journaling, and a read-only reader of a WAL database leaves a ``-shm``
    file behind, unless the file is opened as immutable (safe when no
    ``-wal`` file says that another process is writing it)."""
    path = path.resolve()
    wal = path.with_name(path.name + "-wal")
    flags = "mode=ro" if wal.exists() else "mode=ro&immutable=1"
    return sqlite3.connect(f"file:{quote(str(path))}?{flags}", uri=True)


def inspect_database(path) -> DatabaseContents:
    """Read a COLMAP database without changing it (SQLite, read-only).

    Parameters
    ----------
    path : str or Path
        The database file.

    Returns
    -------
    DatabaseContents

    Raises
    ------
    ReconstructionError
        If the file does not exist, is not an SQLite file, is an SQLite file
        without COLMAP's tables, or holds no images.
    """
    path = Path(path)
    if not path.exists():
        raise ReconstructionError(f"database {path} does not exist")
    if not path.is_file():
        raise ReconstructionError(f"database {path} is not a file")
    if path.stat().st_size == 0:
        raise ReconstructionError(f"database {path} is an empty file, not a COLMAP database")
    try:
        con = _sqlite_readonly(path)
    except sqlite3.Error as e:
        raise ReconstructionError(f"cannot open database {path}: {e}") from None
    try:
        tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        missing = [t for t in REQUIRED_TABLES if t not in tables]
        if missing:
            raise ReconstructionError(f"{path} is an SQLite file but not a COLMAP database "
                                      f"(no table {', '.join(missing)})")
        images = {int(i): (str(n), int(c)) for i, n, c in
                  con.execute("SELECT image_id, name, camera_id FROM images ORDER BY image_id")}
        cameras = {}
        for cid, model, w, h in con.execute("SELECT camera_id, model, width, height FROM cameras"):
            try:
                name = pycolmap.CameraModelId(int(model)).name
            except ValueError:
                name = f"model {model}"
            cameras[int(cid)] = (name, int(w), int(h))
        with_features = {int(r[0]) for r in con.execute("SELECT image_id FROM keypoints WHERE rows > 0")}
        num_matched = int(con.execute("SELECT count(*) FROM matches WHERE rows > 0").fetchone()[0])
        has_rigs = False
        if "rig_sensors" in tables:
            has_rigs = con.execute("SELECT count(*) FROM rig_sensors").fetchone()[0] > 0
        if "frame_data" in tables and not has_rigs:
            has_rigs = con.execute("SELECT 1 FROM frame_data GROUP BY frame_id HAVING count(*) > 1 LIMIT 1"
                                   ).fetchone() is not None
    except sqlite3.DatabaseError as e:
        msg = str(e)
        if "not a database" in msg or "malformed" in msg or "encrypted" in msg:
            raise ReconstructionError(f"{path} is not a COLMAP database (not an SQLite file)") from None
        raise ReconstructionError(f"cannot read database {path}: {msg}") from None
    finally:
        con.close()
    if not images:
        raise ReconstructionError(f"database {path} holds no images; leave out --database to extract features")
    return DatabaseContents(path, images, cameras, with_features, num_matched, has_rigs)


def some_names(names) -> str:
    """The first few of ``names`` (sorted), for a message.

    Parameters
    ----------
    names : iterable of str

    Returns
    -------
    str
        E.g. ``"a.jpg, b.jpg, c.jpg, … (12 in all)"``.
    """
    names = sorted(names)
    shown = ", ".join(names[:_SHOWN])
    return shown + (f", … ({len(names)} in all)" if len(names) > _SHOWN else "")


def check_database(source_database, image_dir, image_names, image_sizes=None, camera_mode: str | None = None,
                   all_images: bool = True) -> DatabaseContents:
    """Check that a given database belongs to the images (read-only).

    Parameters
    ----------
    source_database : str or Path
        The COLMAP database to check.
    image_dir : str or Path
        The image folder (for messages).
    image_names : list of str
        The folder's images, relative to ``image_dir``.
    image_sizes : dict, optional
        ``{name: (width, height)}`` of the image files (from
        :func:`check_images`): each database image's camera must have the
        size of its file.
    camera_mode : {"single", "per-folder", "per-image"}, optional
        If given, the grouping of images into cameras that
        :func:`apply_camera_mode` will make; refused when it cannot be made.
    all_images : bool, optional
        True: the database's images must be exactly ``image_names``;
        False: every database image must be one of ``image_names`` (the
        folder may hold more).

    Returns
    -------
    DatabaseContents

    Raises
    ------
    ReconstructionError
        A file that is not a COLMAP database, image names that do not match
        the folder's, a camera whose size differs from its image's, or a
        camera grouping that cannot be made.
    """
    contents = inspect_database(source_database)
    src, root = contents.path, Path(image_dir)
    in_db, in_folder = set(contents.names), set(image_names)
    extra, absent = in_db - in_folder, (in_folder - in_db) if all_images else set()
    if extra or absent:
        parts = []
        if extra:
            parts.append(f"{len(extra)} of its {len(in_db)} images are not in the folder ({some_names(extra)})")
        if absent:
            parts.append(f"{len(absent)} images of the folder are not in it ({some_names(absent)})")
        raise ReconstructionError(f"database {src} does not belong to the images in {root}: " + "; ".join(parts))
    if image_sizes is not None:
        for name, cid in contents.images.values():
            if name in image_sizes and cid in contents.cameras:
                _, w, h = contents.cameras[cid]
                if (w, h) != tuple(image_sizes[name]):
                    fw, fh = image_sizes[name]
                    raise ReconstructionError(f"database {src} describes image {name} as {w}x{h}, "
                                              f"but the file in {root} is {fw}x{fh}")
    if camera_mode is not None:
        _regrouping(contents, camera_mode)
    return contents


def _regrouping(contents: DatabaseContents, camera_mode: str) -> list[list[int]] | None:
    """The image ids of each camera under ``camera_mode`` (cameras ordered by
    their first image), or None if the database already groups them so."""
    if camera_mode not in CAMERA_MODES:
        raise ValueError(f"camera_mode must be one of {', '.join(CAMERA_MODES)}, got {camera_mode!r}")
    groups: dict[str, list[int]] = {}
    current: dict[int, list[int]] = {}
    for image_id, (name, cid) in contents.images.items():
        groups.setdefault(_camera_key(name, camera_mode), []).append(image_id)
        current.setdefault(cid, []).append(image_id)
    if {frozenset(g) for g in groups.values()} == {frozenset(g) for g in current.values()}:
        return None
    src = contents.path
    if contents.has_rigs:
        raise ReconstructionError(f"database {src} defines camera rigs; --camera-mode {camera_mode} cannot "
                                  f"regroup its images into cameras (it has {len(contents.cameras)} cameras)")
    for key, ids in groups.items():
        sizes = {contents.cameras[contents.images[i][1]][1:] for i in ids if contents.images[i][1] in contents.cameras}
        if len(sizes) > 1:
            where = f"folder {key!r}" if camera_mode == "per-folder" else "the database"
            shown = ", ".join(f"{w}x{h}" for w, h in sorted(sizes))
            raise ReconstructionError(f"--camera-mode {camera_mode}: images of different sizes ({shown}) in {where} "
                                      f"{src} cannot share one camera; use --camera-mode per-folder or per-image")
    return list(groups.values())


def apply_camera_mode(database, camera_mode: str) -> str | None:
    """Regroup a database's images into cameras as ``camera_mode`` says: one
    camera for all images, one per folder, or one per image.

    The cameras, the trivial rigs (one per camera) and the frames (one per
    image) are rewritten, the images' and pose priors' camera ids updated.
    New cameras are ``SIMPLE_DIVISION`` with k = 0, f = 1.2·max(w, h) and no
    focal prior; features and matches are kept.

    Parameters
    ----------
    database : str or Path
        The database to change (a copy: this rewrites its cameras).
    camera_mode : {"single", "per-folder", "per-image"}

    Returns
    -------
    str or None
        What was done (for the log), or None when the database already
        groups its images so.

    Raises
    ------
    ReconstructionError
        If the database defines multi-camera rigs, or images of different
        sizes would share a camera.
    """
    database = Path(database)
    contents = inspect_database(database)
    groups = _regrouping(contents, camera_mode)
    if groups is None:
        return None
    pycolmap.Database.open(database).close()  # brings an older schema up to date (rigs, frames)
    model = int(pycolmap.CameraModelId.SIMPLE_DIVISION.value)
    con = sqlite3.connect(str(database))
    try:
        con.execute("PRAGMA foreign_keys = OFF")
        with con:
            frame_of = {int(d): int(f) for f, d in con.execute(
                "SELECT frame_id, data_id FROM frame_data WHERE sensor_type = ?", (_CAMERA_SENSOR,))}
            next_frame = max(frame_of.values(), default=0) + 1
            for table in ("frame_data", "frames", "rig_sensors", "rigs", "cameras"):
                con.execute(f"DELETE FROM {table}")
            for cid, ids in enumerate(groups, start=1):
                _, w, h = contents.cameras[contents.images[ids[0]][1]]
                params = np.array([1.2 * max(w, h), w / 2.0, h / 2.0, 0.0], dtype="<f8").tobytes()
                con.execute("INSERT INTO cameras (camera_id, model, width, height, params, prior_focal_length) "
                            "VALUES (?, ?, ?, ?, ?, 0)", (cid, model, w, h, params))
                con.execute("INSERT INTO rigs (rig_id, ref_sensor_id, ref_sensor_type) VALUES (?, ?, ?)",
                            (cid, cid, _CAMERA_SENSOR))
                for image_id in ids:
                    frame_id = frame_of.get(image_id)
                    if frame_id is None:
                        frame_id, next_frame = next_frame, next_frame + 1
                    con.execute("UPDATE images SET camera_id = ? WHERE image_id = ?", (cid, image_id))
                    con.execute("INSERT INTO frames (frame_id, rig_id) VALUES (?, ?)", (frame_id, cid))
                    con.execute("INSERT INTO frame_data (frame_id, data_id, sensor_id, sensor_type) "
                                "VALUES (?, ?, ?, ?)", (frame_id, image_id, cid, _CAMERA_SENSOR))
                    con.execute("UPDATE pose_priors SET corr_sensor_id = ? WHERE corr_data_id = ? "
                                "AND corr_sensor_type = ?", (cid, image_id, _CAMERA_SENSOR))
    finally:
        con.close()
    n_old, n_new = len(contents.cameras), len(groups)
    return (f"--camera-mode {camera_mode}: regrouped the {len(contents.images)} images of the copied database "
            f"from {n_old} camera{'s' if n_old > 1 else ''} into {n_new} camera{'s' if n_new > 1 else ''}")


def reuse_database(database, image_dir, camera_mode: str | None = "single", num_threads: int = -1, seed: int = 0,
                   cancellation_token=None, features: FeatureOptions | None = None,
                   show_progress: bool = False) -> dict:
    """Make a copied database ready for a run, keeping its features and
    matches: regroup its cameras (if ``camera_mode``), extract the features
    of images that have none, match if it has no matches (with
    ``features.matcher``, as :func:`extract_and_match`), reset every camera to
    ``SIMPLE_DIVISION`` at k = 0 and verify every pair again with those
    cameras. What is replaced is logged; options that do not apply (its
    matches kept, its features kept) are warned about.

    Parameters
    ----------
    database : str or Path
        The copy to change.
    image_dir : str or Path
        The image folder (for features still missing).
    camera_mode : {"single", "per-folder", "per-image"} or None, optional
        Regroup the images into cameras so (:func:`apply_camera_mode`); None
        keeps the database's cameras.
    num_threads : int, optional
        Threads of COLMAP's steps (-1: all cores).
    seed : int, optional
        Seed of the verification RANSAC.
    cancellation_token : pycolmap.CancellationToken, optional
    features : FeatureOptions, optional
        SIFT options of missing features and the matcher of missing matches.
    show_progress : bool, optional
        Progress bars.

    Returns
    -------
    dict
        What ``summary.json`` records as ``features`` (see
        :func:`extract_and_match`; ``matched`` False when the database's
        matches were kept).

    Raises
    ------
    ReconstructionError
        When the cameras cannot be regrouped, or no pair is verified.
    """
    database = Path(database)
    features = (features or FeatureOptions()).check()
    if camera_mode is not None:
        done = apply_camera_mode(database, camera_mode)
        if done:
            log.info("%s", done)
        else:
            log.info("the database's cameras already follow --camera-mode %s", camera_mode)
    contents = inspect_database(database)
    log.info("reusing the features and matches of the database (%d images, %d matched pairs, %s)",
             len(contents.images), contents.num_matched_pairs, contents.describe_cameras())
    log.info("its cameras are replaced by SIMPLE_DIVISION cameras from k = 0, f = 1.2 max(w, h), no focal prior")
    set_camera_model(database, "SIMPLE_DIVISION")
    without_ids = [i for i in contents.images if i not in contents.images_with_features]
    without = [contents.images[i][0] for i in without_ids]
    if without:
        log.info("extracting the features of %d database images that have none (%s)", len(without), some_names(without))
        with open_database(database) as db:  # matches without keypoints mean nothing
            for i in without_ids:
                for j in contents.images:
                    if j != i and db.exists_matches(i, j):
                        db.delete_matches(i, j)
                    if j != i and db.exists_two_view_geometry(i, j):
                        db.delete_two_view_geometry(i, j)
        reader = pycolmap.ImageReaderOptions(camera_model="SIMPLE_DIVISION")
        _extract(database, image_dir, without, camera_mode or "single", reader, num_threads, cancellation_token,
                 features, show_progress)
    elif features.max_image_size is not None or features.max_num_features is not None:
        log.warning("every database image has features: they are kept, --max-image-size and --max-num-features "
                    "do not apply")
    record = {**features.to_dict(), "num_images_extracted": len(without), "matched": False}
    if contents.num_matched_pairs == 0 or without:
        what = "has no matches" if contents.num_matched_pairs == 0 else "lacks the matches of those images"
        log.info("the database %s: matching its images (%s) ...", what, features.matcher)
        record.update(match_features(database, num_threads, seed, cancellation_token, features, show_progress),
                      matched=True)
    elif features.matcher != "exhaustive":
        log.warning("the database has matches: they are kept, --matcher %s and its options do not apply",
                    features.matcher)
    if contents.num_matched_pairs > 0:
        log.info("re-verifying its %d matched pairs with those cameras (its two-view geometries are replaced)",
                 contents.num_matched_pairs)
        reverify_pairs(database, num_threads, seed, cancellation_token, show_progress=show_progress)
    _check_verified(database)
    if not record["matched"]:
        with open_database(database) as db:
            record.update(num_matched_pairs=int(db.num_matched_image_pairs()),
                          num_verified_pairs=int(db.num_verified_image_pairs()), matching_runtime_s=0.0)
    return record


def _check_verified(database) -> None:
    with open_database(database) as db:
        if db.num_images() < 2:
            raise ReconstructionError("COLMAP could not read at least two of the images")
        if db.num_verified_image_pairs() == 0:
            raise ReconstructionError("no image pair has enough verified matches to reconstruct")


def usable_images(image_dir, camera_mode: str = "single", skip_unreadable: bool = False, source_database=None,
                  features: FeatureOptions | None = None):
    """The images of a run, checked before anything is written.

    Parameters
    ----------
    image_dir : str or Path
        The image folder.
    camera_mode : {"single", "per-folder", "per-image"}, optional
    skip_unreadable : bool, optional
        Skip unreadable images with a warning (:func:`check_images`).
    source_database : str or Path, optional
        A database to reuse, checked against the images
        (:func:`check_database`).
    features : FeatureOptions, optional
        The matcher, whose inputs are checked (:func:`check_matcher_inputs`).

    Returns
    -------
    sizes : dict
        ``{name: (width, height)}`` of the usable images.
    skipped : list of str
        The unreadable images skipped.
    """
    names = list_images(image_dir)
    sizes = check_images(image_dir, names, camera_mode, skip_unreadable)
    if source_database is not None:
        check_database(source_database, image_dir, list(sizes), sizes, camera_mode)
    if features is not None:
        check_matcher_inputs(image_dir, list(sizes), features.check(), source_database)
    return sizes, [n for n in names if n not in sizes]


def prepare_database(database, image_dir, image_names, camera_mode: str = "single", num_threads: int = -1,
                     seed: int = 0, source_database=None, cancellation_token=None, image_sizes=None,
                     features: FeatureOptions | None = None, show_progress: bool = False) -> dict:
    """The database of a run: a checked copy of ``source_database`` (never
    changed) if given, else fresh features and matches.

    A copied database must hold exactly the images ``image_names``
    (:func:`check_database`); its images are regrouped into cameras as
    ``camera_mode`` says and its features and matches are reused, completed
    where missing (:func:`reuse_database`).

    Parameters
    ----------
    database : str or Path
        The database to write (the run's own).
    image_dir : str or Path
        The image folder.
    image_names : list of str
        The images, relative to ``image_dir``.
    camera_mode : {"single", "per-folder", "per-image"}, optional
        One camera for all images, one per sub-folder, or one per image.
    num_threads : int, optional
        Threads of COLMAP's steps (-1: all cores).
    seed : int, optional
        Seed of the verification RANSAC.
    source_database : str or Path, optional
        A COLMAP database of these images to start from.
    cancellation_token : pycolmap.CancellationToken, optional
    image_sizes : dict, optional
        ``{name: (width, height)}`` of the image files, checked against the
        cameras of ``source_database``.
    features : FeatureOptions, optional
        The SIFT options and the matcher (default: exhaustive).
    show_progress : bool, optional
        Progress bars.

    Returns
    -------
    dict
        What ``summary.json`` records as ``features`` (:func:`extract_and_match`,
        :func:`reuse_database`).

    Raises
    ------
    ReconstructionError
        A ``source_database`` that is not a COLMAP database of these images,
        or no verified image pair.
    """
    database = Path(database)
    if source_database is not None:
        src = Path(source_database)
        check_database(src, image_dir, image_names, image_sizes, camera_mode)
        shutil.copyfile(src, database)
        log.info("copied the database %s", src)
        return reuse_database(database, image_dir, camera_mode, num_threads, seed, cancellation_token, features,
                              show_progress)
    log.info("extracting and matching features of %d images ...", len(image_names))
    record = extract_and_match(database, image_dir, image_names, camera_mode, "SIMPLE_DIVISION", num_threads, seed,
                               cancellation_token, features, show_progress)
    _check_verified(database)
    return record
