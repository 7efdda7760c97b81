"""Two builds of the extension side by side: µs per solve of each, in alternating rounds pinned to one core.

    python scripts/bench_ab.py A.so B.so [--solvers f_l1l2_9pt,e_l_6pt,f_l_8pt] [--rounds 7]
        [--instances 2000] [--cpu 1] [--seed 0]

A and B are builds of ``radialinit._core`` (a ``.so`` each, e.g. the module
before and after a change). Every round runs one subprocess per build, pinned
to ``--cpu``, B first in every other round; each loads its build as
``radialinit._core`` and times the batch entry point on the same seeded
noise-free instances (``bench_solvers.py``'s, timed as it does: the median
over chunks of 100, after a warm-up chunk). Per solver it prints each build's median µs, the
ratio B / A of each round (median and range) and the solutions each build
returned: a change of arithmetic shows there first.

``bench_solvers.py`` compares a solver with ``eigvals`` in one process, and
those ratios move by 5–10 % between runs on a shared machine: too much to
judge an engine change of a few per cent. Two builds timed in alternating
pinned rounds see the same load.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

CHUNK = 100


def _load_build(path: Path) -> None:
    """Make ``path`` the ``radialinit._core`` that ``import radialinit`` then finds."""
    spec = importlib.util.spec_from_file_location("radialinit._core", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["radialinit._core"] = module
    spec.loader.exec_module(module)


def worker(build: Path, data: Path, names: list[str]) -> dict:
    import time

    _load_build(build)
    from radialinit import solvers

    out = {}
    with np.load(data) as d:
        for name in names:
            x1s, x2s = d[f"{name}_x1"], d[f"{name}_x2"]
            times = []
            for c in [0] + list(range(len(x1s) // CHUNK)):
                a, b = x1s[c * CHUNK:(c + 1) * CHUNK], x2s[c * CHUNK:(c + 1) * CHUNK]
                t0 = time.perf_counter()
                solvers.batch(name, a, b)
                times.append(time.perf_counter() - t0)
            counts = solvers.batch(name, x1s, x2s)[0]
            out[name] = {"us": 1e6 * float(np.median(times[1:])) / CHUNK, "solutions": int(np.sum(counts))}
    return out


def write_instances(names: list[str], count: int, seed: int, path: Path) -> None:
    from radialinit import solvers

    from bench_solvers import instances  # the same instances as the solver table

    arrays = {}
    for name in names:
        x1s, x2s, _ = instances(solvers.SOLVERS[name], count, seed)
        arrays[f"{name}_x1"], arrays[f"{name}_x2"] = x1s, x2s
    np.savez(path, **arrays)


def run_round(build: Path, data: Path, names: list[str], cpu: int) -> dict:
    cmd = [sys.executable, __file__, "--worker", str(build), "--data", str(data), "--solvers", ",".join(names)]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env,
                          preexec_fn=lambda: os.sched_setaffinity(0, {cpu}))
    if proc.returncode != 0:
        raise SystemExit(f"{build}: the worker failed:\n{proc.stderr}")
    return json.loads(proc.stdout)


def summarize(names: list[str], rounds: list[tuple[dict, dict]]) -> str:
    lines = [f"{'solver':24s} {'A µs':>9s} {'B µs':>9s} {'B / A':>7s} {'range':>15s} {'sols A':>8s} {'sols B':>8s}"]
    for name in names:
        a = [r[0][name]["us"] for r in rounds]
        b = [r[1][name]["us"] for r in rounds]
        ratios = [y / x for x, y in zip(a, b)]
        lines.append(f"{name:24s} {np.median(a):9.1f} {np.median(b):9.1f} {np.median(ratios):7.3f} "
                     f"{min(ratios):7.3f}–{max(ratios):.3f} {rounds[0][0][name]['solutions']:8d} "
                     f"{rounds[0][1][name]['solutions']:8d}")
    return "\n".join(lines)


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("builds", nargs="*", type=Path, help="A.so B.so")
    parser.add_argument("--solvers", default="f_l1l2_9pt,e_l_6pt,f_l_8pt")
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--instances", type=int, default=2000)
    parser.add_argument("--cpu", type=int, default=max(os.sched_getaffinity(0)))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--data", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker is None and len(args.builds) != 2:
        parser.error("give two builds, A.so and B.so")
    for build in args.builds:
        if not build.is_file():
            parser.error(f"no such build: {build}")
    if args.rounds < 1 or args.instances < CHUNK:
        parser.error(f"--rounds must be >= 1 and --instances >= {CHUNK}")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    names = [n for n in args.solvers.split(",") if n]
    if args.worker is not None:
        print(json.dumps(worker(args.worker, args.data, names)))
        return 0
    from radialinit import solvers

    unknown = [n for n in names if n not in solvers.SOLVERS]
    if unknown or not names:
        raise SystemExit(f"unknown solvers {unknown}; known: {', '.join(solvers.SOLVERS)}")
    with tempfile.TemporaryDirectory(prefix="bench_ab_") as tmp:
        data = Path(tmp) / "instances.npz"
        write_instances(names, args.instances, args.seed, data)
        rounds = []
        for k in range(args.rounds):
            order = (0, 1) if k % 2 == 0 else (1, 0)
            got = {i: run_round(args.builds[i], data, names, args.cpu) for i in order}
            rounds.append((got[0], got[1]))
            print(f"round {k + 1}/{args.rounds}: " + ", ".join(
                f"{n} {got[0][n]['us']:.1f} / {got[1][n]['us']:.1f} µs" for n in names), flush=True)
    print(f"A = {args.builds[0]}\nB = {args.builds[1]}\n{args.instances} instances, seed {args.seed}, "
          f"{args.rounds} rounds on cpu {args.cpu}")
    print(summarize(names, rounds))
    return 0


if __name__ == "__main__":
    sys.exit(main())
