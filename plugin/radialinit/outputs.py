"""Outputs: the staged, atomic output folder, ``sparse/<i>/`` models and
``summary.json``."""

from __future__ import annotations

import json
import os
import shutil
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

INCOMPLETE_MARKER = "INCOMPLETE"


STAGING_DIR = ".staging"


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
