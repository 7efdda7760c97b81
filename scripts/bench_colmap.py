"""Our initialisation vs both COLMAP baselines on every example scene.

For each scene (and a short three-view excerpt of the equidistant scene, where
COLMAP's own initialisation has little parallax to work with) it extracts and
matches features once, runs ``radial``, ``colmap`` and ``colmap-division`` on
copies of that database (``radialinit.colmap_init.compare``) and prints, per
method: registered images (%), mean reprojection error, median rotation error
and median camera-centre error after alignment, mean ray-angle calibration
error inside the image circle, time per reconstruction (shared features +
mapping) and its ratio to COLMAP's default measured in the same run. Then the
issue's targets for ours: >= 95 % registered, <= 1 px, <= 0.5 deg median
rotation, <= 0.3 deg mean ray angle.

    python scripts/bench_colmap.py [--threads 2] [--scenes room_division ...] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import logging
import shutil
import tempfile
from pathlib import Path

from radialinit import colmap_init as ci

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "example_data"
EXCERPT = ("courtyard_equidistant", ["courtyard_03.jpg", "courtyard_04.jpg", "courtyard_05.jpg"])
TARGETS = [
    ("registered_pct", ">=", 95.0),
    ("mean_reprojection_error_px", "<=", 1.0),
    ("rotation_error_deg_median", "<=", 0.5),
    ("ray_angle_error_deg_mean", "<=", 0.3),
]


def run_scene(name: str, image_dir: Path, gt_dir: Path, work: Path, threads: int) -> dict:
    opts = ci.ReconstructOptions(num_threads=threads, seed=0, show_progress=False)
    rep = ci.compare(image_dir, work / name, opts, gt_dir)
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
        }
    base = rows["colmap"]["runtime_s"]
    for row in rows.values():
        row["time_ratio_to_colmap"] = row["runtime_s"] / base if base else None
    return rows


def _fmt(v, spec):
    return "-" if v is None else format(v, spec)


def print_table(results: dict) -> None:
    head = (f"{'scene':34s} {'method':16s} {'reg %':>6s} {'reproj px':>9s} {'rot med °':>9s} "
            f"{'centre rel':>10s} {'ray mean °':>10s} {'time s':>7s} {'x colmap':>8s}")
    print(head)
    print("-" * len(head))
    for scene, rows in results.items():
        for method, r in rows.items():
            print(f"{scene:34s} {method:16s} {_fmt(r['registered_pct'], '6.1f')} "
                  f"{_fmt(r['mean_reprojection_error_px'], '9.3f')} {_fmt(r['rotation_error_deg_median'], '9.3f')} "
                  f"{_fmt(r['centre_error_rel_median'], '10.4f')} {_fmt(r['ray_angle_error_deg_mean'], '10.3f')} "
                  f"{_fmt(r['runtime_s'], '7.1f')} {_fmt(r['time_ratio_to_colmap'], '8.2f')}"
                  + (f"  (fallback: {r['fallback']})" if r["fallback"] else ""))
    print()
    print("targets for ours (radial):")
    for scene, rows in results.items():
        ours = rows["radial"]
        checks = []
        for key, op, bound in TARGETS:
            v = ours[key]
            ok = v is not None and (v >= bound if op == ">=" else v <= bound)
            checks.append(f"{key} {op} {bound}: {'PASS' if ok else 'FAIL'} ({_fmt(v, '.3f')})")
        print(f"  {scene}: " + "; ".join(checks))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--scenes", nargs="*", help="example scenes (default: all)")
    parser.add_argument("--no-excerpt", action="store_true", help="skip the three-view excerpt")
    parser.add_argument("--json", type=Path, help="also write the numbers here")
    parser.add_argument("--keep", type=Path, help="keep the outputs (reports) in this folder")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    ci.quiet_colmap()

    scenes = args.scenes or sorted(p.name for p in EXAMPLE.iterdir() if (p / "ground_truth").is_dir())
    work = args.keep or Path(tempfile.mkdtemp(prefix="bench_colmap_"))
    work.mkdir(parents=True, exist_ok=True)
    results = {}
    try:
        for scene in scenes:
            results[scene] = run_scene(scene, EXAMPLE / scene / "images", EXAMPLE / scene / "ground_truth",
                                       work, args.threads)
        if not args.no_excerpt and EXCERPT[0] in scenes:
            scene, names = EXCERPT
            images = work / "excerpt_images"
            images.mkdir(exist_ok=True)
            for n in names:
                shutil.copyfile(EXAMPLE / scene / "images" / n, images / n)
            label = f"{scene}[{names[0][-6:-4]}-{names[-1][-6:-4]}]"
            results[label] = run_scene(label, images, EXAMPLE / scene / "ground_truth", work, args.threads)
    finally:
        if args.keep is None:
            shutil.rmtree(work, ignore_errors=True)
    print_table(results)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
