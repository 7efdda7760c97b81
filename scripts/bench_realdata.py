"""Ours vs COLMAP's baselines on the real fisheye sets of ../shared/realdata/.

For each set it runs ``radialinit.pipeline.compare`` (our start, COLMAP's
default ``SIMPLE_RADIAL`` and ``SIMPLE_DIVISION`` from k = 0, on the same SIFT
features) and measures, against the set's calibration and poses:

* registered images;
* rotation error (median, degrees) and camera-centre error (median, relative
  to the spread of the true centres) after a similarity alignment;
* ray-angle calibration error: the angle between the true viewing ray (the
  set's own lens model, through ``lens.py``) and the estimated camera's ray, on
  a 4-px grid of the pixels whose true ray is at most ``--max-theta`` degrees off
  the axis (90 by default: COLMAP's cameras cannot represent rays beyond 90°),
  mean and median;

beside the best one-parameter division fit of the lens over the same pixels
(the floor of any ``SIMPLE_DIVISION`` calibration). ``--final-model`` is our
start's final camera model (``radialinit.final_model``); ``--colmap-fisheye``
adds COLMAP's own ``OPENCV_FISHEYE`` start (f = 1.2·max(w, h), no prior) on the
same features. The images are read where they are (``boofcv``: the 18 verified
group-A images of ``boofcv_theta_fisheye``, linked into a temporary folder;
``boofcv_all``: its whole folder of 48, two boards, evaluated on those 18);
nothing is copied into the project. ``models``: the images of each model.

    python scripts/bench_realdata.py [--threads 2] [--sets boofcv boofcv_all babelcalib] [--seed 0]
        [--refine-principal-point | --no-refine-principal-point] [--final-model auto] [--colmap-fisheye]
        [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import logging
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pycolmap

from radialinit import pipeline, report
from radialinit.final_model import model_rays
from radialinit.database import open_database, quiet_colmap, reverify_pairs
from radialinit.mapping import colmap_mapping, pipeline_options

ROOT = Path(__file__).resolve().parents[1]
REALDATA = ROOT.parent / "shared" / "realdata"

SETS = {
    "boofcv": {"dir": "boofcv_theta_fisheye", "images": "images/chessboard", "camera": "chessboard",
               "kb4": "chessboard_kb4_fit", "division": "chessboard_division_fit_le90deg",
               "only": lambda name, pose: pose.get("verified", False)},
    # The whole folder (48 images: two boards, chessboard/ and square_grid/), read where it is;
    # the poses are the verified chessboard images'.
    "boofcv_all": {"dir": "boofcv_theta_fisheye", "images": "images", "gt_prefix": "chessboard/",
                   "camera": "chessboard", "kb4": "chessboard_kb4_fit", "division": "chessboard_division_fit_le90deg",
                   "only": lambda name, pose: pose.get("verified", False)},
    "babelcalib": {"dir": "babelcalib_ov_cube", "images": "images", "camera": "ov01", "kb4": "ov01",
                   "division": "ov01_division_fit_le90deg", "only": lambda name, pose: True},
}


def _lens():
    sys.path.insert(0, str(REALDATA))
    import lens  # noqa: E402  (the shared folder's own module, not the project's)

    return lens


def _ground_truth(spec, names, out: Path) -> Path:
    """The set's poses as a COLMAP text model (camera: its OPENCV_FISHEYE fit), for the pose errors,
    its images named as in the reconstruction (``gt_prefix`` + the name in ``poses.json``)."""
    base = REALDATA / spec["dir"]
    cal = json.loads((base / "calibration.json").read_text())["cameras"][spec["kb4"]]
    poses = json.loads((base / "poses.json").read_text())["images"]
    params = cal.get("colmap_OPENCV_FISHEYE")
    out.mkdir(parents=True, exist_ok=True)
    (out / "cameras.txt").write_text(f"1 OPENCV_FISHEYE {cal['width']} {cal['height']} "
                                     + " ".join(repr(float(v)) for v in params) + "\n")
    lines = []
    for i, name in enumerate(names, start=1):
        T = np.asarray(poses[name]["cam_from_world"], float)
        x, y, z, w = (float(v) for v in pycolmap.Rotation3d(T[:3, :3]).quat)
        tx, ty, tz = (float(v) for v in T[:3, 3])
        lines += [f"{i} {w!r} {x!r} {y!r} {z!r} {tx!r} {ty!r} {tz!r} 1 {spec.get('gt_prefix', '')}{name}", ""]
    (out / "images.txt").write_text("\n".join(lines) + "\n")
    (out / "points3D.txt").write_text("")
    return out


def _angles(a, b) -> np.ndarray:
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b)))


def ray_errors(true_cam, est_rays_fn, width, height, max_theta_deg) -> dict:
    xs, ys = np.meshgrid(np.arange(2.0, width, 4.0), np.arange(2.0, height, 4.0))
    px = np.column_stack([xs.ravel(), ys.ravel()])
    true, ok = true_cam.unproject(px)
    ok &= np.degrees(np.arccos(np.clip(true[:, 2], -1, 1))) <= max_theta_deg
    with np.errstate(invalid="ignore"):
        err = _angles(true[ok], est_rays_fn(px[ok]))
    err = np.where(np.isfinite(err), err, 90.0)  # a pixel the camera cannot unproject counts as 90°
    return {"ray_angle_error_deg_mean": float(err.mean()), "ray_angle_error_deg_median": float(np.median(err))}


def colmap_fisheye(shared_db: Path, image_dir: Path, work: Path, threads: int, seed: int) -> list:
    """COLMAP's incremental mapping from its own start with ``OPENCV_FISHEYE``
    cameras (f = 1.2·max(w, h), no prior, k = 0), on a copy of ``shared_db``."""
    db = work / "colmap_opencv_fisheye.db"
    shutil.copyfile(shared_db, db)
    with open_database(db) as d:
        for cam in d.read_all_cameras():
            d.update_camera(pycolmap.Camera.create_from_model_name(cam.camera_id, "OPENCV_FISHEYE",
                                                                   1.2 * max(cam.width, cam.height), cam.width,
                                                                   cam.height))
    reverify_pairs(db, threads, seed)
    return colmap_mapping(db, pipeline_options(threads, seed, image_dir))


def _measured(rec, gt: Path, true_cam, width, height, max_theta) -> dict:
    errs = report.pose_errors(rec, pycolmap.Reconstruction(str(gt)))
    row = {k: errs.get(k) for k in ("rotation_error_deg_median", "centre_error_rel_median")}
    cam = next(iter(rec.cameras.values()))
    row.update(ray_errors(true_cam, lambda p: model_rays(cam, p), width, height, max_theta))
    row["camera"] = f"{cam.model.name} " + ", ".join(f"{v:.4g}" for v in cam.params)
    return row


def run_set(key: str, work: Path, threads: int, seed: int, max_theta: float, refine_pp: bool | None = None,
            final_model: str = "SIMPLE_DIVISION", with_colmap_fisheye: bool = False) -> dict:
    lens = _lens()
    spec = SETS[key]
    base = REALDATA / spec["dir"]
    poses = json.loads((base / "poses.json").read_text())["images"]
    names = sorted((n for n, p in poses.items() if spec["only"](n, p)), key=lambda n: (len(n), n))
    if "gt_prefix" in spec:
        image_dir = base / spec["images"]  # the whole folder; compare writes to work / key only
    else:
        image_dir = work / f"{key}_images"
        image_dir.mkdir(parents=True, exist_ok=True)
        for n in names:
            link = image_dir / n
            if not link.exists():
                link.symlink_to(base / spec["images"] / n)
    gt = _ground_truth(spec, names, work / f"{key}_gt")
    cal_json = base / "calibration.json"
    true_cam = lens.load_camera(cal_json, spec["camera"], convention="colmap")
    fit = lens.load_camera(cal_json, spec["division"], convention="colmap")
    width, height = json.loads(cal_json.read_text())["cameras"][spec["camera"]]["width"], \
        json.loads(cal_json.read_text())["cameras"][spec["camera"]]["height"]
    opts = pipeline.ReconstructOptions(num_threads=threads, seed=seed, show_progress=False, overwrite=True,
                                       refine_principal_point=refine_pp, final_model=final_model)
    t0 = time.perf_counter()
    rep = pipeline.compare(image_dir, work / key, opts)
    rows = {"best division fit": ray_errors(true_cam, lambda p: fit.unproject(p)[0], width, height, max_theta)}
    for method, r in rep["methods"].items():
        row = {"registered": f"{r['num_registered_images']}/{r['num_images']}",
               "num_registered_images": r["num_registered_images"], "runtime_s": r["runtime_s"],
               "models": [m["num_registered_images"] for m in
                          json.loads((work / key / method / "summary.json").read_text())["models"]],
               "fallback": r["init"].get("fallback")}
        sparse = work / key / method / "sparse" / "0"
        if sparse.is_dir():
            row.update(_measured(pycolmap.Reconstruction(str(sparse)), gt, true_cam, width, height, max_theta))
        rows[method] = row
    if with_colmap_fisheye:
        models = colmap_fisheye(work / key / "database.db", image_dir, work, threads, seed)
        row = {"registered": f"{models[0].num_reg_images() if models else 0}/{len(names)}", "fallback": None}
        if models:
            row.update(_measured(models[0], gt, true_cam, width, height, max_theta))
        rows["colmap OPENCV_FISHEYE"] = row
    rows["_runtime_s"] = time.perf_counter() - t0
    return rows


def _fmt(v, spec):
    return "-" if v is None else format(v, spec)


def print_table(results: dict) -> None:
    print(f"{'set':12s} {'method':18s} {'registered':>10s} {'rot med °':>9s} {'centre rel':>10s} "
          f"{'ray mean °':>10s} {'ray med °':>9s} {'models':>8s}  camera")
    for key, rows in results.items():
        for method, r in rows.items():
            if method.startswith("_"):
                continue
            print(f"{key:12s} {method:18s} {r.get('registered', '-'):>10s} "
                  f"{_fmt(r.get('rotation_error_deg_median'), '9.3f')} {_fmt(r.get('centre_error_rel_median'), '10.4f')} "
                  f"{_fmt(r.get('ray_angle_error_deg_mean'), '10.3f')} {_fmt(r.get('ray_angle_error_deg_median'), '9.3f')} "
                  f"{'+'.join(map(str, r.get('models', []))) or '-':>8s}  "
                  f"{r.get('camera', '')}" + (f"  (fallback: {r['fallback']})" if r.get("fallback") else ""))
        print(f"{key:12s} (all three methods in {rows['_runtime_s']:.0f} s)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--sets", nargs="*", choices=sorted(SETS), default=sorted(SETS))
    parser.add_argument("--max-theta", type=float, default=90.0, help="largest true ray angle evaluated (deg)")
    parser.add_argument("--refine-principal-point", action=argparse.BooleanOptionalAction, default=None,
                        help="radialinit's option: free the principal points without an image circle always, "
                             "never (--no-...), or by default when the data asks for it")
    parser.add_argument("--final-model", default="SIMPLE_DIVISION", help="our start's final camera model")
    parser.add_argument("--colmap-fisheye", action="store_true",
                        help="add COLMAP's own OPENCV_FISHEYE start (no prior) on the same features")
    parser.add_argument("--keep", type=Path, help="keep the outputs here")
    parser.add_argument("--json", type=Path, help="also write the numbers here")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    quiet_colmap()
    if not REALDATA.is_dir():
        sys.exit(f"no real data at {REALDATA}")
    work = args.keep or Path(tempfile.mkdtemp(prefix="bench_realdata_"))
    results = {k: run_set(k, work, args.threads, args.seed, args.max_theta, args.refine_principal_point,
                          args.final_model, args.colmap_fisheye) for k in args.sets}
    print_table(results)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
