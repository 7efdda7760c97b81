"""Outputs: the staged, atomic output folder, ``sparse/<i>/`` models and
``summary.json``."""

from __future__ import annotations

import json
import os
import shutil
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from radialinit.errors import ReconstructionError

INCOMPLETE_MARKER = "INCOMPLETE"


STAGING_DIR = ".staging"

# What a run of ``reconstruct`` or ``compare`` writes into OUTPUT_DIR: a folder
# holding any of these holds a run. (SQLite's journal files of an old database
# must go with it: a stale ``-wal`` would be replayed into the new one.)
RUN_ENTRIES = ("summary.json", "report.json", "report.html", "sparse", "database.db",
               "database.db-wal", "database.db-shm", "database.db-journal",
               "radial", "colmap", "colmap-division")


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and not p.is_symlink() and p != p.parent:
        p = p.parent
    return p


def previous_run(output_dir) -> list[str]:
    """The entries of an earlier run in ``output_dir`` (names from
    ``RUN_ENTRIES``), empty if it holds none."""
    out = Path(output_dir)
    if not out.is_dir():
        return []
    return [name for name in RUN_ENTRIES if (out / name).exists() or (out / name).is_symlink()]


def check_output_dir(output_dir, overwrite: bool = False, inputs=()) -> None:
    """Refuse an OUTPUT_DIR this run cannot or must not write, before
    anything is created.

    Parameters
    ----------
    output_dir : str or Path
        Where the run will write.
    overwrite : bool, optional
        Allow replacing an earlier run (its ``RUN_ENTRIES``) in ``output_dir``.
        Without it such a folder is refused, unless it is marked
        ``INCOMPLETE`` (an interrupted or failed run, which a rerun replaces).
    inputs : iterable of (str, path), optional
        The run's inputs, e.g. ``[("IMAGE_DIR", images), ("--database", db)]``:
        refused when they lie inside an entry that the run would replace.

    Raises
    ------
    ReconstructionError
        OUTPUT_DIR is a file or a broken link, cannot be created or written
        (the message names the path and why), holds another run, or holds an
        input the run would replace.
    """
    out = Path(output_dir)
    if out.is_symlink() and not out.exists():
        raise ReconstructionError(f"OUTPUT_DIR {out} is a broken symbolic link")
    if out.exists() and not out.is_dir():
        raise ReconstructionError(f"OUTPUT_DIR {out} is a file, not a folder")
    base = _nearest_existing(out.absolute())
    if base.is_symlink() and not base.exists():
        raise ReconstructionError(f"cannot create OUTPUT_DIR {out}: {base} is a broken symbolic link")
    if not base.is_dir():
        raise ReconstructionError(f"cannot create OUTPUT_DIR {out}: {base} is a file, not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        what = "write to OUTPUT_DIR" if base == out.absolute() else "create OUTPUT_DIR"
        raise ReconstructionError(f"cannot {what} {out}: no write permission on {base}")
    old = previous_run(out)
    if old and not overwrite and not (out / INCOMPLETE_MARKER).exists():
        raise ReconstructionError(f"OUTPUT_DIR {out} holds another run ({', '.join(old)}); "
                                  "choose another folder or pass --overwrite to replace it")
    replaced = [(out / name).resolve() for name in old] + [(out / STAGING_DIR).resolve()]
    for label, path in inputs:
        if path is None:
            continue
        p = Path(path).resolve()
        for entry in replaced:
            if p == entry or entry in p.parents:
                raise ReconstructionError(f"{label} {path} lies inside {entry.name} of OUTPUT_DIR {out}, which this "
                                          "run replaces; move it elsewhere or choose another OUTPUT_DIR")


@contextmanager
def staged_output(output_dir, overwrite: bool = False):
    """Write into ``OUTPUT_DIR/.staging`` and publish into ``OUTPUT_DIR`` only
    on success.

    While running (or after an interruption or a failure) ``OUTPUT_DIR``
    holds an ``INCOMPLETE`` marker; a rerun discards the stale staging folder.
    On success every entry of an earlier run (``RUN_ENTRIES``) is replaced:
    the folder then holds this run only (other files are left alone).

    Parameters
    ----------
    output_dir : str or Path
        The output folder (created if missing).
    overwrite : bool, optional
        Allow replacing an earlier complete run (:func:`check_output_dir`).

    Yields
    ------
    Path
        The staging folder to write into.

    Raises
    ------
    ReconstructionError
        From :func:`check_output_dir`, before anything is created, or when
        the folder cannot be written.
    """
    check_output_dir(output_dir, overwrite)
    out = Path(output_dir)
    marker = out / INCOMPLETE_MARKER
    stage = out / STAGING_DIR
    try:
        out.mkdir(parents=True, exist_ok=True)
        _write_atomic(marker, "radialinit has not finished writing this folder (still running or interrupted); "
                              "rerun the command to restart.\n")
        shutil.rmtree(stage, ignore_errors=True)
        stage.mkdir()
    except OSError as e:
        raise ReconstructionError(f"cannot write to OUTPUT_DIR {out}: {e.strerror or e} "
                                  f"({e.filename or out})") from None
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
    """Move every entry of ``stage`` into ``out``; every entry of an earlier
    run (``RUN_ENTRIES``, and any name the new run writes) is moved away first
    and deleted at the end, so that two runs never mix. The summary goes in
    last, so that its presence means the rest is in place."""
    entries = sorted(stage.iterdir(), key=lambda p: p.name == "summary.json")
    old = stage / ".old"
    old.mkdir()
    for name in dict.fromkeys([*RUN_ENTRIES, *(e.name for e in entries)]):
        dest = out / name
        if dest.exists() or dest.is_symlink():
            os.replace(dest, old / name)
    for entry in entries:
        os.replace(entry, out / entry.name)
    shutil.rmtree(stage)


@dataclass
class MethodResult:
    """What one initialisation method produced."""

    init: str
    models: list
    init_info: dict
    runtime_s: float
    lambda_votes: dict | None = None  # per camera, the pooled λ profile (radialinit.calibrate)


def summarize(result: MethodResult, num_images: int, runtime_s: float) -> dict:
    """The ``summary.json`` content of one reconstruction."""
    from radialinit.report import reconstruction_stats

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
        "cameras": _cameras(best, result) if best is not None else [],
        "init": result.init_info,
        "runtime_s": float(runtime_s),
        "mapping_runtime_s": float(result.runtime_s),
    }


def _cameras(rec, result: MethodResult) -> list:
    """The model's cameras (:func:`radialinit.report.camera_dict`), each with
    the number of registered images it serves and whether our calibrated
    focal length was the prior of the two-view re-verification (ours without
    a fallback; the baselines verify without one)."""
    from radialinit.report import camera_dict

    used = {}
    for image_id in rec.reg_image_ids():
        cid = rec.image(image_id).camera_id
        used[cid] = used.get(cid, 0) + 1
    ours = result.init == "radial" and not (result.init_info or {}).get("fallback")
    return [{**camera_dict(c), "num_images": used.get(cid, 0), "focal_prior_used_for_verification": ours}
            for cid, c in sorted(rec.cameras.items())]


def write_models(models, sparse_dir) -> None:
    """``sparse_dir/0``, ``1``, … (COLMAP binary), largest model first."""
    for i, rec in enumerate(models):
        d = Path(sparse_dir) / str(i)
        d.mkdir(parents=True)
        rec.write_binary(str(d))


def write_result(stage, result: MethodResult, num_images: int, runtime_s: float, extra: dict | None = None) -> dict:
    """``stage/sparse/<i>/`` and ``stage/summary.json`` (:func:`summarize`,
    updated with ``extra``); returns the summary."""
    write_models(result.models, Path(stage) / "sparse")
    summary = summarize(result, num_images, runtime_s)
    summary.update(extra or {})
    (Path(stage) / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary
