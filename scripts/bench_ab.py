"""Two builds of the extension side by side: µs per solve of each, interleaved chunk by chunk in one process pinned to one core.

    python scripts/bench_ab.py A.so B.so [--solvers f_l1l2_9pt,e_l_6pt,f_l_8pt] [--rounds 12]
        [--instances 2000] [--cpu 1] [--seed 0]

A and B are builds of ``radialinit._core`` (a ``.so`` each, e.g. the module
before and after a change, both of this project). One process loads both
(as two modules) and times their batch entry points on the same seeded
noise-free instances (``bench_solvers.py``'s) in chunks of 100: in every
round each chunk runs through A and B back to back, B first for every other
chunk. Per solver and build, the µs per solve is the sum over chunks of the
chunk's fastest round (and, beside it, of its median round) over the
instances; B / A is their ratio. The solutions each build returned come
last: a change of arithmetic shows there first.

``bench_solvers.py`` compares a solver with ``eigvals`` in one process, and
those ratios move by 5–10 % between runs on a shared machine: too much to
judge an engine change of a few per cent. Two builds timed on the same chunk
a few milliseconds apart see the same load, and a chunk's fastest round is
the one least disturbed. Session 17's form of this script (one subprocess
per build and round, medians) still ranged ±5 % a round under load.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time
from pathlib import Path

import numpy as np

CHUNK = 100


def load_build(path: Path, package: str):
    """The extension module at ``path``, loaded as ``<package>._core``."""
    spec = importlib.util.spec_from_file_location(f"{package}._core", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def time_pair(batch_a, batch_b, x1s, x2s, rounds: int) -> tuple[np.ndarray, np.ndarray]:
    """Seconds per (round, chunk) of each build, the two interleaved chunk by chunk."""
    chunks = len(x1s) // CHUNK
    times = np.zeros((2, rounds, chunks))
    batch_a(x1s[:CHUNK], x2s[:CHUNK])  # warm-up
    batch_b(x1s[:CHUNK], x2s[:CHUNK])
    for r in range(rounds):
        for c in range(chunks):
            a, b = x1s[c * CHUNK:(c + 1) * CHUNK], x2s[c * CHUNK:(c + 1) * CHUNK]
            for k in ((0, 1) if (r + c) % 2 == 0 else (1, 0)):
                t0 = time.perf_counter()
                (batch_a, batch_b)[k](a, b)
                times[k, r, c] = time.perf_counter() - t0
    return times[0], times[1]


def us_per_solve(times: np.ndarray, how) -> float:
    return 1e6 * float(np.sum(how(times, axis=0))) / (times.shape[1] * CHUNK)


def summarize(rows: list[dict]) -> str:
    lines = [f"{'solver':24s} {'A µs':>9s} {'B µs':>9s} {'B / A':>7s}   {'median: A':>9s} {'B':>7s} {'B / A':>7s} "
             f"{'sols A':>8s} {'sols B':>8s}"]
    for r in rows:
        lines.append(f"{r['name']:24s} {r['a_min']:9.1f} {r['b_min']:9.1f} {r['b_min'] / r['a_min']:7.3f}   "
                     f"{r['a_med']:9.1f} {r['b_med']:7.1f} {r['b_med'] / r['a_med']:7.3f} "
                     f"{r['sols_a']:8d} {r['sols_b']:8d}")
    return "\n".join(lines)


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("builds", nargs=2, type=Path, help="A.so B.so")
    parser.add_argument("--solvers", default="f_l1l2_9pt,e_l_6pt,f_l_8pt")
    parser.add_argument("--rounds", type=int, default=12)
    parser.add_argument("--instances", type=int, default=2000)
    parser.add_argument("--cpu", type=int, default=max(os.sched_getaffinity(0)))
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    for build in args.builds:
        if not build.is_file():
            parser.error(f"no such build: {build}")
    if args.rounds < 1 or args.instances < CHUNK:
        parser.error(f"--rounds must be >= 1 and --instances >= {CHUNK}")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    names = [n for n in args.solvers.split(",") if n]
    os.sched_setaffinity(0, {args.cpu})
    builds = [load_build(path, f"bench_ab_{tag}") for path, tag in zip(args.builds, "ab")]
    sys.modules["radialinit._core"] = builds[0]  # the package's module, for the instances
    from radialinit import solvers

    from bench_solvers import instances  # the same instances as the solver table

    unknown = [n for n in names if n not in solvers.SOLVERS]
    if unknown or not names:
        raise SystemExit(f"unknown solvers {unknown}; known: {', '.join(solvers.SOLVERS)}")
    rows = []
    for name in names:
        x1s, x2s, _ = instances(solvers.SOLVERS[name], args.instances, args.seed)
        batch_a, batch_b = (getattr(b, name + "_batch") for b in builds)
        ta, tb = time_pair(batch_a, batch_b, x1s, x2s, args.rounds)
        rows.append({"name": name, "a_min": us_per_solve(ta, np.min), "b_min": us_per_solve(tb, np.min),
                     "a_med": us_per_solve(ta, np.median), "b_med": us_per_solve(tb, np.median),
                     "sols_a": int(np.sum(batch_a(x1s, x2s)[0])), "sols_b": int(np.sum(batch_b(x1s, x2s)[0]))})
        print(f"{name}: A {rows[-1]['a_min']:.1f} µs, B {rows[-1]['b_min']:.1f} µs", flush=True)
    print(f"A = {args.builds[0]}\nB = {args.builds[1]}\n{args.instances} instances, seed {args.seed}, "
          f"{args.rounds} rounds on cpu {args.cpu}; µs per solve from each chunk's fastest round, then its median round")
    print(summarize(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
