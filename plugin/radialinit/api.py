"""The Python entry point in pycolmap's style: :func:`incremental_mapping`
takes a database made by ``pycolmap`` (or hloc) and returns the models, as
``pycolmap.incremental_mapping`` does, but starts them with our calibrated
cameras and initial pair."""

from __future__ import annotations

import logging
import shutil
import tempfile
from pathlib import Path

import pycolmap

from radialinit.database import check_database, check_images, list_images, reuse_database
from radialinit.errors import ReconstructionError
from radialinit.outputs import write_models

log = logging.getLogger(__name__)

__all__ = ["incremental_mapping"]


def _model_folders(output_path: Path) -> list[Path]:
    """The ``<i>/`` model folders of an earlier run in ``output_path``."""
    if not output_path.is_dir():
        return []
    return sorted(p for p in output_path.iterdir() if p.is_dir() and p.name.isdigit())


def incremental_mapping(database_path, image_path, output_path, options=None) -> dict[int, pycolmap.Reconstruction]:
    """Incremental mapping from our start, like ``pycolmap.incremental_mapping``.

    Every camera of the database is calibrated from many image pairs (focal
    length and division-model distortion), every pair is verified again with
    those cameras, the initial pair is chosen for parallax, and COLMAP's
    incremental mapping continues from it; the intrinsics are then refined
    in a guarded global bundle adjustment. When the calibration cannot be
    trusted, COLMAP's default start (``SIMPLE_RADIAL``) is used instead, with
    a warning.

    The work is done on a copy of ``database_path``, which is left unchanged
    unless ``options.modify_input_database`` is True. The database's cameras
    (how images share them) are kept: ``options.camera_mode`` does not apply
    here. Its features and matches are reused; images without features get
    them, and a database without matches is matched first (with
    ``options.features.matcher``, exhaustive by default).

    Parameters
    ----------
    database_path : str or Path
        A COLMAP database with features (and usually matches), e.g. from
        ``pycolmap.extract_features`` and ``pycolmap.match_exhaustive``.
    image_path : str or Path
        The image folder the database's image names are relative to.
    output_path : str or Path
        Where to write the models, as ``output_path/0/``, ``1/``, …
        (COLMAP binary, largest model first). Created if missing; earlier
        ``<i>/`` folders are refused unless ``options.overwrite``, which
        removes them.
    options : radialinit.ReconstructOptions, optional
        ``init``, ``focal_prior``, ``final_model``, ``num_threads``, ``seed``, the
        thresholds, ``show_progress``, ``overwrite``, ``skip_unreadable``,
        ``modify_input_database`` and ``features`` (for features and matches
        the database lacks) apply.

    Returns
    -------
    dict of int to pycolmap.Reconstruction
        The models by index (largest first); empty if none could be started.

    Raises
    ------
    ReconstructionError
        A file that is not a COLMAP database, database images missing from
        ``image_path``, an earlier run in ``output_path``, no verified pair.
    ValueError
        Invalid options.

    Examples
    --------
    >>> pycolmap.extract_features(db, images)          # doctest: +SKIP
    >>> pycolmap.match_exhaustive(db)                   # doctest: +SKIP
    >>> models = radialinit.incremental_mapping(db, images, out)  # doctest: +SKIP
    >>> models[0].cameras                               # doctest: +SKIP
    """
    from radialinit.pipeline import ReconstructOptions, map_database

    opts = (options or ReconstructOptions()).check()
    database_path, image_path, output_path = Path(database_path), Path(image_path), Path(output_path)
    # Every check before anything is written.
    folder = list_images(image_path)
    contents = check_database(database_path, image_path, folder, all_images=False)
    sizes = check_images(image_path, contents.names, "per-image", opts.skip_unreadable)
    check_database(database_path, image_path, folder, sizes, all_images=False)
    if output_path.exists() and not output_path.is_dir():
        raise ReconstructionError(f"output_path {output_path} is a file, not a folder")
    old = _model_folders(output_path)
    if old and not opts.overwrite:
        raise ReconstructionError(f"output_path {output_path} already holds models ({', '.join(p.name for p in old)}); "
                                  "choose another folder or set options.overwrite")
    try:
        output_path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ReconstructionError(f"cannot create output_path {output_path}: {e.strerror or e}") from None

    with tempfile.TemporaryDirectory(prefix=".radialinit-", dir=output_path) as tmp:
        if opts.modify_input_database:
            work = database_path
            log.info("working in the database %s itself (modify_input_database)", database_path)
        else:
            work = Path(tmp) / "database.db"
            shutil.copyfile(database_path, work)
        reuse_database(work, image_path, None, opts.num_threads, opts.seed, features=opts.features,
                       show_progress=opts.show_progress)
        result = map_database(work, image_path, opts)
    for p in old:
        shutil.rmtree(p)
    write_models(result.models, output_path)
    if not result.models:
        log.warning("no model could be started (%s)", result.init_info.get("fallback") or "too few matches")
    return dict(enumerate(result.models))
