#!/usr/bin/env python3
"""Every robust estimator configuration, time and |Δλ| side by side (issue 13, item 3).

    python scripts/bench_estimators.py [--trials 20] [--rig-pairs 24] [--rig-seeds 2] [--database rig.db]

Configurations: model ``f_l1l2`` with the solvers f_l1l2_9pt, f_l1l2_12pt,
f_l1l2_16pt and model ``f_l`` with f_l_8pt, f_l_9pt; each with
``method="ransac"`` (LO-RANSAC + refinement) and ``method="kernel_voting"``;
every other argument of :func:`radialinit.estimate_two_view` at its default.
Each is run on

* **the seed's protocol** (``radialinit.synthetic.make_two_view``: 1000
  matches, 20 % mismatches, σ = 1 px on both images, τ = 1 px; λ = (−0.2, −0.3)
  for ``f_l1l2``, λ = −0.3 for ``f_l``, whose model has one λ), ``--trials``
  seeded instances per cell (instance i and RANSAC seed i are the same for
  every configuration);
* **real-motion pairs of the rendered rig capture** (example_data/rig_fisheye:
  four different fisheye lenses, none a division lens, on a walking head).
  SIFT features are extracted and matched exhaustively once with pycolmap
  into a temporary database (``--database`` keeps it for the next run);
  ``--rig-pairs`` cross-camera pairs (both λ free: ``f_l1l2`` only) and
  ``--rig-pairs`` same-camera pairs at least two frames apart (``f_l1l2`` and
  ``f_l``), drawn at random (seeded) round-robin over the camera pairs, each
  with ``--rig-seeds`` RANSAC seeds; every putative match, the true principal
  points, the calibration stage's τ = 2 px and λ range (−3.5, 1); |Δλ|
  against each camera's best division fit λ_n
  (``scene.json``: ``best_division_fit.lambda_n``, the floor of any division
  model of these lenses).

|Δλ| is the larger of the two λ errors (normalized units); a failed estimate
counts as |Δλ| = ∞. Time is the wall time of the call, single-threaded
(OMP/BLAS threads 1), all configurations of one instance run back to back so
that they see the same machine load; each time is also given as a ratio to
the estimator that was the default before this benchmark (``f_l1l2_9pt`` /
``f_l_8pt`` with ``ransac``), measured in the same run. The last lines name,
per model, the fastest ``ransac`` solver whose median |Δλ| is no worse than
that baseline's on every data set (ratio of medians within ``--tolerance``, or
a 90 % bootstrap interval of the ratio that reaches 1), and the default of this
build (radialinit.two_view.MODELS). The per-run numbers go to ``--json``.
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import logging  # noqa: E402
import re  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from radialinit import estimate_two_view, solvers  # noqa: E402
from radialinit.synthetic import make_two_view  # noqa: E402
from radialinit.two_view import MODELS  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RIG = ROOT / "example_data" / "rig_fisheye"
log = logging.getLogger("bench_estimators")

CONFIGS = [(model, solver, method)
           for model, names in (("f_l1l2", ("f_l1l2_9pt", "f_l1l2_12pt", "f_l1l2_16pt")), ("f_l", ("f_l_8pt", "f_l_9pt")))
           for solver in names for method in ("ransac", "kernel_voting")]
# The default of each model before this benchmark (issue 13.3): the reference of the time ratios.
BASELINE = {"f_l1l2": ("f_l1l2_9pt", "ransac"), "f_l": ("f_l_8pt", "ransac")}
SYNTHETIC_LAMBDAS = {"f_l1l2": (-0.2, -0.3), "f_l": (-0.3, -0.3)}
RIG_THRESHOLD_PX = 2.0            # radialinit.calibrate.CalibrationOptions: τ for real lenses
RIG_LAMBDA_RANGE = (-3.5, 1.0)    # ... and its λ range (the 200° lens has λ_n = -1.28)


@dataclass
class Cell:
    """The runs of one configuration on one data set."""

    times: list = field(default_factory=list)
    errors: list = field(default_factory=list)
    iterations: list = field(default_factory=list)
    inliers: list = field(default_factory=list)
    groups: list = field(default_factory=list)  # instance / rig pair of each run (the bootstrap's unit)
    better: float = float("nan")  # paired with the old default (see paired())
    worse: float = float("nan")
    ratio_ci: tuple = (float("nan"), float("nan"))

    def add(self, seconds: float, err: float, res, group: int) -> None:
        self.groups.append(group)
        self.times.append(seconds)
        self.errors.append(err)
        self.iterations.append(res.num_iterations)
        self.inliers.append(res.num_inliers)

    def summary(self) -> dict:
        e = np.asarray(self.errors, float)
        return {"runs": len(e), "success": float(np.mean(np.isfinite(e))), "median_s": float(np.median(self.times)),
                "median_dlambda": float(np.median(e)), "p90_dlambda": float(np.percentile(e, 90)),
                "median_iterations": float(np.median(self.iterations)),
                "median_inliers": float(np.median(self.inliers)),
                "better": self.better, "worse": self.worse, "ratio_ci": list(self.ratio_ci),
                "errors": [float(v) for v in self.errors], "times_s": self.times, "groups": self.groups}


def run_one(x1, x2, size1, size2, model, solver, method, seed, **kw):
    t0 = time.perf_counter()
    res = estimate_two_view(x1, x2, size1, size2, model=model, solver=solver, method=method, seed=seed, **kw)
    return time.perf_counter() - t0, res


def dlambda(res, truth1: float, truth2: float) -> float:
    if not res.success:
        return float("inf")
    return max(abs(res.lambda1 - truth1), abs(res.lambda2 - truth2))


# ---------------------------------------------------------------- the seed's protocol


def synthetic(trials: int) -> dict:
    cells: dict = {}
    for i in range(trials):
        data = {}
        for model, (l1, l2) in SYNTHETIC_LAMBDAS.items():
            data[model] = make_two_view(1000, inlier_ratio=0.8, lambda1=l1, lambda2=l2, noise_px=1.0, seed=i)
        for model, solver, method in CONFIGS:
            p, (l1, l2) = data[model], SYNTHETIC_LAMBDAS[model]
            dt, res = run_one(p.x1_px, p.x2_px, p.image_size, None, model, solver, method, i, threshold_px=1.0)
            cells.setdefault((model, solver, method), Cell()).add(dt, dlambda(res, l1, l2), res, i)
        log.info("synthetic trial %d/%d done", i + 1, trials)
    return cells


# ---------------------------------------------------------------- the rig capture


def rig_database(path: Path | None, num_threads: int) -> Path:
    """SIFT features of every rig image and exhaustive matches, in `path` (made
    if missing) or a temporary database."""
    import pycolmap

    if path is not None and path.exists():
        log.info("reusing the rig database %s", path)
        return path
    if path is None:
        path = Path(tempfile.mkdtemp(prefix="bench_estimators_")) / "rig.db"
    path.parent.mkdir(parents=True, exist_ok=True)
    log.info("extracting and matching SIFT features of %s into %s", RIG / "images", path)
    pycolmap.logging.minloglevel = 2
    t0 = time.perf_counter()
    pycolmap.extract_features(path, RIG / "images", camera_mode=pycolmap.CameraMode.PER_FOLDER,
                              extraction_options=pycolmap.FeatureExtractionOptions(num_threads=num_threads),
                              device=pycolmap.Device.cpu)
    pycolmap.match_exhaustive(path, matching_options=pycolmap.FeatureMatchingOptions(num_threads=num_threads),
                              device=pycolmap.Device.cpu)
    log.info("features and matches in %.0f s", time.perf_counter() - t0)
    return path


@dataclass
class RigPair:
    name1: str
    name2: str
    cam1: dict
    cam2: dict
    x1: np.ndarray
    x2: np.ndarray

    @property
    def same_camera(self) -> bool:
        return self.cam1["name"] == self.cam2["name"]


def _frame(name: str) -> int:
    return int(re.search(r"frame_(\d+)", name).group(1))


def rig_pairs(database: Path, per_kind: int, min_matches: int, seed: int = 0) -> list[RigPair]:
    """`per_kind` same-camera and `per_kind` cross-camera pairs with at least
    `min_matches` putative matches, drawn at random (seeded) round-robin over
    the camera pairs, so that every lens and every frame gap is represented;
    same-camera pairs at least 2 frames apart (consecutive frames are 1.8 cm
    apart: almost a pure rotation, F is not determined)."""
    import pycolmap

    scene = json.loads((RIG / "scene.json").read_text())
    cams = {c["name"]: c for c in scene["cameras"]}
    rng = np.random.default_rng(seed)
    with pycolmap.Database.open(database) as db:
        images = {im.image_id: im.name for im in db.read_all_images()}
        ids, counts = db.read_num_matches()
        groups: dict = {}
        for pair_id, n in sorted(zip(ids, counts)):
            if n < min_matches:
                continue
            i1, i2 = pycolmap.pair_id_to_image_pair(pair_id)
            n1, n2 = images[i1], images[i2]
            c1, c2 = n1.split("/")[0], n2.split("/")[0]
            if c1 == c2 and abs(_frame(n1) - _frame(n2)) < 2:
                continue
            groups.setdefault((c1 == c2, tuple(sorted((c1, c2)))), []).append((i1, i2))
        chosen = []
        for same in (True, False):
            queues = [[v[j] for j in rng.permutation(len(v))] for k, v in sorted(groups.items()) if k[0] == same]
            picked = 0
            while picked < per_kind and any(queues):
                for q in queues:
                    if q and picked < per_kind:
                        chosen.append(q.pop(0))
                        picked += 1
        pairs = []
        for i1, i2 in chosen:
            m = np.asarray(db.read_matches(i1, i2), dtype=np.int64).reshape(-1, 2)
            k1, k2 = db.read_keypoints(i1)[:, :2], db.read_keypoints(i2)[:, :2]
            n1, n2 = images[i1], images[i2]
            pairs.append(RigPair(n1, n2, cams[n1.split("/")[0]], cams[n2.split("/")[0]],
                                 k1[m[:, 0]].astype(float), k2[m[:, 1]].astype(float)))
    return pairs


def rig(database: Path, per_kind: int, min_matches: int, seeds: int) -> tuple[dict, list]:
    scene = json.loads((RIG / "scene.json").read_text())
    size = (scene["width"], scene["height"])
    pairs = rig_pairs(database, per_kind, min_matches)
    log.info("rig: %d same-camera and %d cross-camera pairs", sum(p.same_camera for p in pairs),
             sum(not p.same_camera for p in pairs))
    cells: dict = {}
    for i, p in enumerate(pairs):
        kind = "rig, same camera" if p.same_camera else "rig, cross-camera"
        truth1, truth2 = p.cam1["best_division_fit"]["lambda_n"], p.cam2["best_division_fit"]["lambda_n"]
        for seed in range(seeds):
            for model, solver, method in CONFIGS:
                if model == "f_l" and not p.same_camera:
                    continue  # one λ for two different lenses: not this model's data
                dt, res = run_one(p.x1, p.x2, size, size, model, solver, method, seeds * i + seed,
                                  threshold_px=RIG_THRESHOLD_PX, lambda_range=RIG_LAMBDA_RANGE,
                                  principal_point1=p.cam1["principal_point"], principal_point2=p.cam2["principal_point"])
                cells.setdefault((kind, model, solver, method), Cell()).add(dt, dlambda(res, truth1, truth2), res, i)
        log.info("rig pair %d/%d (%s / %s, %d matches) done", i + 1, len(pairs), p.name1, p.name2, len(p.x1))
    return cells, [(p.name1, p.name2, len(p.x1)) for p in pairs]


# ---------------------------------------------------------------- report


def paired(cells: dict, resamples: int = 2000) -> None:
    """The comparison with the old default on the same runs: the share of runs
    with a |Δλ| lower / higher by more than 10 % (and 1e-4), and a 90 %
    bootstrap interval of the ratio of median |Δλ| (instances or rig pairs
    resampled, with all their runs)."""
    rng = np.random.default_rng(0)
    for (data, model, solver, method), c in cells.items():
        base = cells.get((data, model, *BASELINE[model]))
        e, b = np.asarray(c.errors), np.asarray(base.errors)
        with np.errstate(invalid="ignore"):
            margin = np.maximum(1e-4, 0.1 * np.where(np.isfinite(b), b, 0.0))
            c.better, c.worse = float(np.mean(e < b - margin)), float(np.mean(e > b + margin))
        groups = np.asarray(c.groups)
        members = [np.flatnonzero(groups == g) for g in np.unique(groups)]
        ratios = []
        for _ in range(resamples):
            idx = np.concatenate([members[k] for k in rng.integers(0, len(members), len(members))])
            denominator = np.median(b[idx])
            ratios.append(np.median(e[idx]) / denominator if denominator > 0 else np.nan)
        c.ratio_ci = tuple(float(q) for q in np.nanpercentile(ratios, [5, 95]))


def table(rows: dict) -> list[str]:
    """rows[(data, model, solver, method)] = summary."""
    lines = ["| data | model | solver | method | runs | success | median ms | × old default | median abs Δλ "
             "| p90 abs Δλ | median abs Δλ / old default's (90 % CI) | runs with abs Δλ 10 % lower / higher than old "
             "default's | median iterations | median inliers |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for (data, model, solver, method), s in rows.items():
        base = rows.get((data, model, *BASELINE[model]))
        ratio = s["median_s"] / base["median_s"] if base else float("nan")
        default = " (default)" if (solver, method) == (MODELS[model][0][0], "ransac") else ""
        is_base = (solver, method) == BASELINE[model]
        vs = "—" if is_base else f"{100 * s['better']:.0f}% / {100 * s['worse']:.0f}%"
        ratio_dl = s["median_dlambda"] / base["median_dlambda"] if base and base["median_dlambda"] > 0 else float("nan")
        ci = "—" if is_base else f"{ratio_dl:.2f} ({s['ratio_ci'][0]:.2f}–{s['ratio_ci'][1]:.2f})"
        lines.append(f"| {data} | {model} | `{solver}`{default} | {method} | {s['runs']} | {100 * s['success']:.0f}% "
                     f"| {1e3 * s['median_s']:.0f} | {ratio:.3f} | {s['median_dlambda']:.4f} "
                     f"| {s['p90_dlambda']:.4f} | {ci} | {vs} | {s['median_iterations']:.0f} "
                     f"| {s['median_inliers']:.0f} |")
    return lines


def verdict(rows: dict, tolerance: float) -> list[str]:
    """Per model: the fastest ransac solver whose median |Δλ| is no worse than
    the old default's on every data set: a ratio of medians of at most
    1 + `tolerance`, or a 90 % bootstrap interval of that ratio that reaches 1
    (no difference beyond the sampling noise)."""
    out = []
    for model, (base_solver, base_method) in BASELINE.items():
        datas = [d for d in dict.fromkeys(d for d, m, _, _ in rows if m == model)]
        best = None
        for solver in dict.fromkeys(s for _, m, s, _ in rows if m == model):
            ok, ratios = True, []
            for d in datas:
                s, b = rows.get((d, model, solver, "ransac")), rows.get((d, model, base_solver, base_method))
                if s is None or b is None:
                    continue
                r = s["median_dlambda"] / b["median_dlambda"] if b["median_dlambda"] > 0 else 1.0
                ok &= solver == base_solver or r <= 1 + tolerance or s["ratio_ci"][0] <= 1.0
                ratios.append(s["median_s"] / b["median_s"])
            if ok and ratios and (best is None or max(ratios) < best[1]):
                best = (solver, max(ratios))
        default = MODELS[model][0][0]
        out.append(f"- {model}: the fastest ransac solver at no worse median |Δλ| (ratio ≤ {1 + tolerance:g}, or a "
                   f"90 % interval that reaches 1) on {', '.join(datas)}: `{best[0]}`, at most {best[1]:.3f}× the time of "
                   f"the old default `{base_solver}`; the default of this build: `{default}`" if best
                   else f"- {model}: none")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20, help="seeded instances of the seed's protocol per cell")
    ap.add_argument("--rig-pairs", type=int, default=24, help="same-camera and cross-camera rig pairs, each")
    ap.add_argument("--rig-min-matches", type=int, default=100, help="putative matches a rig pair needs")
    ap.add_argument("--rig-seeds", type=int, default=2, help="RANSAC seeds per rig pair")
    ap.add_argument("--database", type=Path, help="rig feature database: reused if it exists, else made here")
    ap.add_argument("--no-rig", action="store_true", help="only the seed's protocol")
    ap.add_argument("--threads", type=int, default=2, help="threads for SIFT extraction and matching")
    ap.add_argument("--tolerance", type=float, default=0.1, help="relative |Δλ| tolerance of the verdict")
    ap.add_argument("--json", type=Path, default=ROOT / "bench_out" / "estimators" / "results.json")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    solvers.require(sorted({s for _, s, _ in CONFIGS}))

    t0 = time.perf_counter()
    cells = {("synthetic", *k): c for k, c in synthetic(args.trials).items()}
    pairs = []
    if not args.no_rig:
        rig_cells, pairs = rig(rig_database(args.database, args.threads), args.rig_pairs, args.rig_min_matches,
                               args.rig_seeds)
        cells.update(rig_cells)
    paired(cells)
    rows = {k: c.summary() for k, c in cells.items()}
    order = ["synthetic", "rig, same camera", "rig, cross-camera"]
    rows = dict(sorted(rows.items(), key=lambda kv: (order.index(kv[0][0]), kv[0][1] != "f_l1l2",
                                                     CONFIGS.index(kv[0][1:]))))
    lines = [f"Estimators (scripts/bench_estimators.py --trials {args.trials} --rig-pairs {args.rig_pairs} "
             f"--rig-seeds {args.rig_seeds}), "
             f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {time.perf_counter() - t0:.0f} s:", ""]
    lines += table(rows) + [""] + verdict(rows, args.tolerance)
    text = "\n".join(lines)
    print(text)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"rows": [{"data": k[0], "model": k[1], "solver": k[2], "method": k[3], **v}
                                              for k, v in rows.items()],
                                     "rig_pairs": pairs, "table": text}, indent=2))
    log.info("results in %s", args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
