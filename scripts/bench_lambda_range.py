#!/usr/bin/env python3
"""Noise-free stability of every solver over the λ range of real lenses (issue 13, item 2).

    python scripts/bench_lambda_range.py [--solvers a,b] [--count 2000] [--seed 0]

Instances: radialinit.synthetic.fisheye (512–1280 px images, points over the
whole image disc up to 100° off axis, beyond 90° too). Cells: λ in
normalized units (F solvers) in [-2, 0.5] and in calibrated units (E solvers)
in [-6, 0.5], cut into five intervals, and the old test interval
[-0.8, 0.1] for comparison; the two-λ solvers get λ1 and λ2 drawn independently
from the cell, each image with its own lens; every solver at its minimal
point count. Per cell (``--count`` instances, the same seed for every solver
of a kind, so a solver and its ``_unscaled`` variant see the same instances):
the failure rate (no solution within 1e-6 relative λ error, the larger of the
two for two-λ solvers), the median and 95th percentile of the log10 relative
λ error of the closest solution (tests/solver_metrics.py), and µs per solve
(median over chunks of 100 through the batch entry point, single-threaded).
Markdown table to stdout and to ``--out``/results.md, numbers to results.json.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse
import json
import logging
import sys
import time
from pathlib import Path

import numpy as np

from radialinit import solvers
from radialinit.synthetic.fisheye import fisheye_instances

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from solver_metrics import closest_errors, quantiles  # noqa: E402

log = logging.getLogger("bench_lambda_range")
CELLS = {  # per kind: λ intervals in the solver's units; the last one is the old test range
    "normalized": [(-2.0, -1.5), (-1.5, -1.0), (-1.0, -0.5), (-0.5, 0.0), (0.0, 0.5), (-0.8, 0.1)],
    "calibrated": [(-6.0, -4.5), (-4.5, -3.0), (-3.0, -1.5), (-1.5, 0.0), (0.0, 0.5), (-0.8, 0.1)],
}
CHUNK = 100
DEFAULT_SOLVERS = "f_l1l2_9pt,e_l_6pt,f_l_8pt,f_l1l2_16pt,f_l1l2_12pt,f_l_9pt"


def cell_instances(spec: solvers.SolverSpec, cell: tuple[float, float], count: int, seed: int):
    return fisheye_instances(spec.num_points, count, lambda1=cell, lambda2=None if spec.single_lambda else cell,
                             calibrated=spec.essential, seed=seed)


def time_per_solve(name: str, x1s: np.ndarray, x2s: np.ndarray) -> float:
    """µs per solve: median over chunks of CHUNK, after one warm-up chunk."""
    times = []
    for c in [0] + list(range(len(x1s) // CHUNK)):
        t0 = time.perf_counter()
        solvers.batch(name, x1s[c * CHUNK:(c + 1) * CHUNK], x2s[c * CHUNK:(c + 1) * CHUNK])
        times.append(time.perf_counter() - t0)
    return 1e6 * float(np.median(times[1:])) / CHUNK


def run_cell(name: str, cell: tuple[float, float], count: int, seed: int) -> dict:
    spec = solvers.SOLVERS[name]
    x1s, x2s, truths = cell_instances(spec, cell, count, seed)
    err = closest_errors(*solvers.batch(name, x1s, x2s), truths, essential=spec.essential).log10_lambda
    q = quantiles(err)
    return {"low": cell[0], "high": cell[1], "fail": float(np.mean(err > -6)), "median_log10": q["median"],
            "p95_log10": q["p95"], "no_solution": float(np.mean(np.isinf(err))),
            "us_per_solve": time_per_solve(name, x1s, x2s) if count >= CHUNK else float("nan")}


def markdown(results: dict[str, list[dict]]) -> str:
    head = "| solver | λ units | λ cell | fail > 1e-6 | median log10 err | p95 log10 err | no solution | µs / solve |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for name, rows in results.items():
        units = "calibrated" if solvers.SOLVERS[name].essential else "normalized"
        for r in rows:
            lines.append(f"| `{name}` | {units} | [{r['low']:g}, {r['high']:g}] | {100 * r['fail']:.2f}% "
                         f"| {r['median_log10']:.1f} | {r['p95_log10']:.1f} | {100 * r['no_solution']:.2f}% "
                         f"| {r['us_per_solve']:.1f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solvers", default=DEFAULT_SOLVERS, help="comma-separated solver names")
    ap.add_argument("--count", type=int, default=2000, help="instances per cell")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("bench_out/lambda_range"))
    args = ap.parse_args(argv)
    names = [n for n in args.solvers.split(",") if n]
    try:
        solvers.require(names)
    except ValueError as e:
        ap.error(str(e))
    if args.count < 1:
        ap.error("--count must be >= 1")
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    results = {}
    for name in names:
        kind = "calibrated" if solvers.SOLVERS[name].essential else "normalized"
        results[name] = []
        for k, cell in enumerate(CELLS[kind]):
            log.info("%s, λ in %s", name, cell)
            results[name].append(run_cell(name, cell, args.count, args.seed + k))
    report = (f"{args.count} noise-free instances per cell (radialinit.synthetic.fisheye), seed {args.seed}.\n\n"
              + markdown(results))
    print(report)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.md").write_text(report + "\n")
    (args.out / "results.json").write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
