#!/usr/bin/env python3
"""Where the Gröbner solvers spend their time, phase by phase.

Each solver runs over the noise-free instances of ``bench_solvers.py`` (same
seed, λ in [-0.8, 0.1]) through ``radialinit._core.phase_profile``: the batch
entry point with a timer around each phase (``cpp/radialinit/poly/phase_times.h``:
elimination of the epipolar system and frame choice, the chart rule, the
reduced system, filling the template, its LU, basis selection and action
matrix, eigenvalues, root recovery, polishing with back-substitution). The
table gives µs per solve, each the median over ``--repeats`` rounds, and in the
same rounds the unprofiled batch (``solvers.batch``) beside the profiled total:
their ratio is the timers' own cost. ``other`` is what no phase holds (the
batch loop, coordinate scaling, bookkeeping).

Usage: ``python scripts/bench_phases.py [--solvers f_l1l2_9pt,e_l_6pt,f_l_8pt]
[--instances 2000] [--repeats 5]``; ``_chart33`` variants need the variants
build (``-DRADIALINIT_BENCHMARK_VARIANTS=ON``).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from radialinit import _core, solvers

from bench_solvers import instances  # the same instances as the solver table

DEFAULT_SOLVERS = "f_l1l2_9pt,e_l_6pt,f_l_8pt"
PHASES: tuple[str, ...] = tuple(_core.PHASE_NAMES)
LABELS = {
    "elimination": "epipolar Gauss–Jordan + frame choice",
    "chart_rule": "chart rule",
    "reduced_system": "reduced system (`Polynomial` products)",
    "fill": "filling the template",
    "lu": "LU on E \\| R (sparse, then dense)",
    "basis": "X_R, basis selection, action matrix",
    "eigenvalues": "eigenvalues (Hessenberg + Francis QR)",
    "root_recovery": "root recovery (eigenvectors, or a linear solve)",
    "polish": "polishing + back-substitution",
}


def profile(name: str, x1s, x2s, repeats: int) -> dict[str, float]:
    """µs per solve of each phase, of the profiled total and of the unprofiled
    batch, medians over `repeats` alternating rounds."""
    n = len(x1s)
    rounds = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        solvers.batch(name, x1s, x2s)
        plain = time.perf_counter() - t0
        seconds = _core.phase_profile(name, x1s, x2s)
        seconds["other"] = seconds["total"] - sum(seconds[p] for p in PHASES)
        seconds["unprofiled"] = plain
        rounds.append({k: 1e6 * v / n for k, v in seconds.items()})
    return {k: float(np.median([r[k] for r in rounds])) for k in rounds[0]}


def table(results: dict[str, dict[str, float]], shapes: dict[str, str]) -> str:
    names = list(results)
    lines = ["| phase | " + " | ".join(f"`{n}` ({shapes[n]})" for n in names) + " |",
             "|---|" + "---|" * len(names)]
    for key in (*PHASES, "other"):
        lines.append(f"| {LABELS.get(key, key)} | " + " | ".join(f"{results[n][key]:.1f}" for n in names) + " |")
    lines.append("| **total (profiled)** | " + " | ".join(f"**{results[n]['total']:.1f}**" for n in names) + " |")
    lines.append("| unprofiled batch, same rounds | " + " | ".join(f"{results[n]['unprofiled']:.1f}" for n in names)
                 + " |")
    lines.append("| profiled / unprofiled | " + " | ".join(
        f"{results[n]['total'] / results[n]['unprofiled']:.3f}" for n in names) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solvers", default=DEFAULT_SOLVERS, help="comma-separated Gröbner solvers")
    ap.add_argument("--instances", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    names = [n for n in args.solvers.split(",") if n]
    solvers.require(names)
    if args.instances < 1 or args.repeats < 1:
        ap.error("--instances and --repeats must be positive")
    results, shapes = {}, {}
    for name in names:
        spec = solvers.SOLVERS[name]
        x1s, x2s, _ = instances(spec, args.instances, args.seed)
        results[name] = profile(name, x1s[:args.instances], x2s[:args.instances], args.repeats)
        shapes[name] = f"S = {spec.max_solutions}"
        if all(results[name][p] == 0.0 for p in PHASES):
            print(f"{name} has no timed phases (not a Gröbner solver)", file=sys.stderr)
    print(f"µs per solve, {args.instances} noise-free instances (seed {args.seed}), "
          f"median of {args.repeats} rounds, single-threaded\n")
    print(table(results, shapes))
    return 0


if __name__ == "__main__":
    sys.exit(main())
