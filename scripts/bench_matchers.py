"""What the matching choice does on the rendered rig capture (``example_data/rig_fisheye``,
4 cameras x 10 frames, one camera per folder): exhaustive vs sequential matching
(several overlaps), each a whole ``radialinit reconstruct`` run
(``radialinit.pipeline.reconstruct``, our start), side by side in one run.

Per matcher: matching time (SIFT matching + COLMAP's verification, from
``summary.json``), pairs matched and verified, registered images, the ground-truth
metrics of ``scripts/bench_colmap.py`` (median rotation error and camera-centre
error after alignment, mean ray-angle error per camera over its image circle) and
the run's total time, with the time ratios to exhaustive matching of the same run.

Sequential matching orders images by name: with one camera per folder the 10 frames
of each camera follow each other (cam0/frame_00 … cam0/frame_09, cam1/frame_00 …),
so it pairs frames of one camera, and of two cameras only across a folder boundary.
Loop detection needs a vocabulary tree file: give one with ``--vocab-tree`` to add
sequential runs with loop detection (none ships with pycolmap, so they are skipped
by default).

    python scripts/bench_matchers.py [--threads 1] [--overlaps 3 5] [--vocab-tree PATH] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import tempfile
from pathlib import Path

import pycolmap

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_colmap import _regions, _scene_info  # noqa: E402  (the rig's evaluation, shared)

from radialinit import pipeline, report  # noqa: E402
from radialinit.database import FeatureOptions, quiet_colmap  # noqa: E402
from radialinit.errors import ReconstructionError  # noqa: E402

SCENE = Path(__file__).resolve().parents[1] / "example_data" / "rig_fisheye"


def configurations(overlaps, vocab_tree) -> dict:
    """Label -> FeatureOptions of every run, exhaustive first."""
    runs = {"exhaustive": FeatureOptions()}
    for k in overlaps:
        runs[f"sequential {k}"] = FeatureOptions(matcher="sequential", sequential_overlap=k)
        if vocab_tree is not None:
            runs[f"sequential {k} + loops"] = FeatureOptions(matcher="sequential", sequential_overlap=k,
                                                             loop_detection=True, vocab_tree=vocab_tree)
    return runs


def run_one(features: FeatureOptions, out: Path, threads: int, seed: int) -> dict:
    opts = pipeline.ReconstructOptions(num_threads=threads, seed=seed, show_progress=False, overwrite=True,
                                       camera_mode="per-folder", features=features)
    try:
        s = pipeline.reconstruct(SCENE / "images", out, opts)
    except ReconstructionError as e:  # a matcher that leaves too little to start from is a result
        return {"error": " ".join(str(e).split())}
    gt = pycolmap.Reconstruction(str(SCENE / "ground_truth"))
    rec = pycolmap.Reconstruction(str(out / "sparse" / "0"))
    errs = report.ground_truth_errors(rec, gt, 8.0, _regions(_scene_info(SCENE / "images")))
    f = s["features"]
    return {
        "matching_s": f["matching_runtime_s"],
        "num_matched_pairs": f["num_matched_pairs"],
        "num_verified_pairs": f["num_verified_pairs"],
        "num_registered_images": s["num_registered_images"],
        "num_images": s["num_images"],
        "num_models": s["num_models"],
        "rotation_error_deg_median": errs.get("rotation_error_deg_median"),
        "centre_error_rel_median": errs.get("centre_error_rel_median"),
        "ray_angle_error_deg_mean_per_camera": errs.get("ray_angle_error_deg_mean_per_camera"),
        "runtime_s": s["runtime_s"],
        "fallback": s["init"].get("fallback"),
    }


def _fmt(v, spec):
    return "-" if v is None else format(v, spec)


def print_table(rows: dict) -> None:
    base = rows["exhaustive"]
    head = (f"{'matcher':24s} {'match s':>7s} {'x exh':>6s} {'pairs':>5s} {'verif':>5s} {'reg':>5s} {'models':>6s} "
            f"{'rot med °':>9s} {'centre rel':>10s} {'total s':>7s} {'x exh':>6s}  ray mean ° per camera")
    print(head)
    print("-" * len(head))
    for label, r in rows.items():
        if "error" in r:
            print(f"{label:24s} failed: {r['error']}")
            continue
        per = r["ray_angle_error_deg_mean_per_camera"] or {}
        ratio_m = r["matching_s"] / base["matching_s"] if base.get("matching_s") else None
        ratio_t = r["runtime_s"] / base["runtime_s"] if base.get("runtime_s") else None
        print(f"{label:24s} {r['matching_s']:7.1f} {_fmt(ratio_m, '6.2f')} {r['num_matched_pairs']:5d} "
              f"{r['num_verified_pairs']:5d} {r['num_registered_images']:2d}/{r['num_images']:<2d} {r['num_models']:6d} "
              f"{_fmt(r['rotation_error_deg_median'], '9.3f')} {_fmt(r['centre_error_rel_median'], '10.4f')} "
              f"{r['runtime_s']:7.1f} {_fmt(ratio_t, '6.2f')}  "
              + " ".join(f"{v:.3f}" for _, v in sorted(per.items()))
              + (f"  (fallback: {r['fallback']})" if r["fallback"] else ""))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--overlaps", type=int, nargs="*", default=[3, 5], help="sequential overlaps to run")
    parser.add_argument("--vocab-tree", type=Path, help="a vocabulary tree file: adds runs with loop detection")
    parser.add_argument("--json", type=Path, help="also write the numbers here")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    quiet_colmap()
    runs = configurations(args.overlaps, args.vocab_tree)
    with tempfile.TemporaryDirectory(prefix="bench_matchers_") as work:
        rows = {label: run_one(features, Path(work) / f"run{i}", args.threads, args.seed)
                for i, (label, features) in enumerate(runs.items())}
    print_table(rows)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
