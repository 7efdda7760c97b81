"""Our initialisation vs both COLMAP baselines on every example scene.

For each scene (and a short three-view excerpt of the equidistant scene, where
COLMAP's own initialisation has little parallax to work with) it extracts and
matches features once, runs ``radial``, ``colmap`` and ``colmap-division`` on
copies of that database (``radialinit.pipeline.compare``) and prints, per
method: registered images (%), mean reprojection error, median rotation error
and median camera-centre error after alignment, mean ray-angle calibration
error inside the image circle, time per reconstruction (shared features +
mapping) and its ratio to COLMAP's default measured in the same run. Then the
issue's targets for ours: >= 95 % registered, <= 1 px, <= 0.5 deg median
rotation, <= 0.3 deg mean ray angle.

Scenes whose scene.json lists several cameras (``rig_fisheye``) run with one
camera per folder; their ray angle is measured per camera over the lens's image
circle (rays up to 89° off the axis) and set beside the best division fit of
that lens over the same pixels, with the rig's own targets: every camera within
0.15° of its fit, median rotation <= 0.5°, >= 95 % registered. ``--seeds``
repeats every scene with other seeds; ``--final-model`` is our start's
final camera model (``radialinit.final_model``; default ``SIMPLE_DIVISION``).

    python scripts/bench_colmap.py [--threads 2] [--scenes room_division ...] [--seeds 0 1 2]
        [--final-model auto] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import logging
import shutil
import tempfile
from pathlib import Path

import pycolmap

from radialinit import pipeline as ci
from radialinit import report
from radialinit.database import quiet_colmap

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "example_data"
EXCERPT = ("courtyard_equidistant", ["courtyard_03.jpg", "courtyard_04.jpg", "courtyard_05.jpg"])
TARGETS = [
    ("registered_pct", ">=", 95.0),
    ("mean_reprojection_error_px", "<=", 1.0),
    ("rotation_error_deg_median", "<=", 0.5),
    ("ray_angle_error_deg_mean", "<=", 0.3),
]
RIG_TARGETS = [("registered_pct", ">=", 95.0), ("rotation_error_deg_median", "<=", 0.5)]


def _scene_info(image_dir: Path) -> dict:
    path = image_dir.parent / "scene.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def _regions(info: dict) -> dict | None:
    """True camera id -> (principal point, image-circle radius) of a multi-camera scene."""
    cams = info.get("cameras")
    if not cams:
        return None
    return {c["camera_id"]: (tuple(c["principal_point"]), c["image_circle_radius_px"]) for c in cams}


def run_scene(name: str, image_dir: Path, gt_dir: Path, work: Path, threads: int, seed: int = 0,
              final_model: str = "SIMPLE_DIVISION") -> dict:
    info = _scene_info(image_dir)
    regions = _regions(info)
    opts = ci.ReconstructOptions(num_threads=threads, seed=seed, show_progress=False, overwrite=True,
                                 camera_mode="per-folder" if regions else "single", final_model=final_model)
    rep = ci.compare(image_dir, work / f"{name}_seed{seed}", opts, gt_dir)
    gt = pycolmap.Reconstruction(str(gt_dir))
    rows = {}
    for method, r in rep["methods"].items():
        rows[method] = {
            "registered_pct": 100.0 * r["num_registered_images"] / r["num_images"],
            "num_registered_images": r["num_registered_images"],
            "num_images": r["num_images"],
            "mean_reprojection_error_px": r.get("mean_reprojection_error_px"),
            "rotation_error_deg_median": r.get("rotation_error_deg_median"),
            "centre_error_rel_median": r.get("centre_error_rel_median"),
            "ray_angle_error_deg_mean": r.get("ray_angle_error_deg_mean"),
            "runtime_s": r["runtime_s"],
            "fallback": r["init"].get("fallback"),
            "cameras": {str(c["camera_id"]): c["model"] for c in r.get("cameras") or []},
        }
        sparse = work / f"{name}_seed{seed}" / method / "sparse" / "0"
        if regions and sparse.is_dir():
            errs = report.calibration_errors(pycolmap.Reconstruction(str(sparse)), gt, 8.0, regions)
            rows[method]["ray_angle_error_deg_mean_per_camera"] = errs.get("ray_angle_error_deg_mean_per_camera")
    if regions:
        rows["best division fit"] = {"ray_angle_error_deg_mean_per_camera": {
            str(c["camera_id"]): c["best_division_fit"]["mean_ray_error_deg"] for c in info["cameras"]}}
    base = rows["colmap"]["runtime_s"]
    for method, row in rows.items():
        if "runtime_s" in row:
            row["time_ratio_to_colmap"] = row["runtime_s"] / base if base else None
    return rows


def _fmt(v, spec):
    return "-" if v is None else format(v, spec)


def print_table(results: dict) -> None:
    head = (f"{'scene':34s} {'method':17s} {'reg %':>6s} {'reproj px':>9s} {'rot med °':>9s} "
            f"{'centre rel':>10s} {'ray mean °':>10s} {'time s':>7s} {'x colmap':>8s}  per camera ray mean °")
    print(head)
    print("-" * len(head))
    for scene, rows in results.items():
        for method, r in rows.items():
            per = r.get("ray_angle_error_deg_mean_per_camera")
            per_text = " ".join(f"{v:.3f}" for _, v in sorted(per.items())) if per else ""
            if "runtime_s" not in r:  # the fit row
                print(f"{scene:34s} {method:17s} {'':>6s} {'':>9s} {'':>9s} {'':>10s} {'':>10s} {'':>7s} {'':>8s}  {per_text}")
                continue
            print(f"{scene:34s} {method:17s} {_fmt(r['registered_pct'], '6.1f')} "
                  f"{_fmt(r['mean_reprojection_error_px'], '9.3f')} {_fmt(r['rotation_error_deg_median'], '9.3f')} "
                  f"{_fmt(r['centre_error_rel_median'], '10.4f')} {_fmt(r['ray_angle_error_deg_mean'], '10.3f')} "
                  f"{_fmt(r['runtime_s'], '7.1f')} {_fmt(r['time_ratio_to_colmap'], '8.2f')}  {per_text}"
                  + (f"  [{' '.join(sorted(set(r['cameras'].values())))}]" if method == "radial" else "")
                  + (f"  (fallback: {r['fallback']})" if r["fallback"] else ""))
    print()
    print("targets for ours (radial):")
    for scene, rows in results.items():
        ours = rows["radial"]
        checks = []
        rig = "best division fit" in rows
        for key, op, bound in (RIG_TARGETS if rig else TARGETS):
            v = ours[key]
            ok = v is not None and (v >= bound if op == ">=" else v <= bound)
            checks.append(f"{key} {op} {bound}: {'PASS' if ok else 'FAIL'} ({_fmt(v, '.3f')})")
        if rig:
            fit = rows["best division fit"]["ray_angle_error_deg_mean_per_camera"]
            per = ours.get("ray_angle_error_deg_mean_per_camera") or {}
            worst = max((per.get(c, 90.0) - f for c, f in fit.items()), default=None)
            checks.append(f"every camera within 0.15 deg of its fit: {'PASS' if worst is not None and worst <= 0.15 else 'FAIL'}"
                          f" (worst {_fmt(worst, '+.3f')})")
            checks.append(f"no fallback: {'PASS' if not ours['fallback'] else 'FAIL'}")
        print(f"  {scene}: " + "; ".join(checks))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--scenes", nargs="*", help="example scenes (default: all)")
    parser.add_argument("--no-excerpt", action="store_true", help="skip the three-view excerpt")
    parser.add_argument("--seeds", type=int, nargs="*", default=[0], help="run every scene with each seed")
    parser.add_argument("--final-model", default="SIMPLE_DIVISION", help="our start's final camera model")
    parser.add_argument("--json", type=Path, help="also write the numbers here")
    parser.add_argument("--keep", type=Path, help="keep the outputs (reports) in this folder")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    quiet_colmap()

    scenes = args.scenes or sorted(p.name for p in EXAMPLE.iterdir() if (p / "ground_truth").is_dir())
    work = args.keep or Path(tempfile.mkdtemp(prefix="bench_colmap_"))
    work.mkdir(parents=True, exist_ok=True)
    results = {}
    try:
        for scene in scenes:
            for seed in args.seeds:
                label = scene if len(args.seeds) == 1 else f"{scene} (seed {seed})"
                results[label] = run_scene(scene, EXAMPLE / scene / "images", EXAMPLE / scene / "ground_truth",
                                           work, args.threads, seed, args.final_model)
        if not args.no_excerpt and EXCERPT[0] in scenes:
            scene, names = EXCERPT
            images = work / "excerpt_images"
            images.mkdir(exist_ok=True)
            for n in names:
                shutil.copyfile(EXAMPLE / scene / "images" / n, images / n)
            label = f"{scene}[{names[0][-6:-4]}-{names[-1][-6:-4]}]"
            results[label] = run_scene(label, images, EXAMPLE / scene / "ground_truth", work, args.threads,
                                       final_model=args.final_model)
    finally:
        if args.keep is None:
            shutil.rmtree(work, ignore_errors=True)
    print_table(results)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
