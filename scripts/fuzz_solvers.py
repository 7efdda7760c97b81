"""Fuzz every solver of the table (radialinit.solvers.SOLVERS) on random and
adversarial inputs (tests/adversarial.py) and count what the solver contract
forbids: crashes (the process dies), hangs, exceptions on finite input,
non-finite outputs and more solutions than the table's max_solutions.

Call ``i`` of a solver gets input kind ``KINDS[i % len(KINDS)]`` drawn from
``numpy.random.default_rng([seed, crc32(name), i])``, so every finding is
reproduced from ``(name, i, seed)``. Calls run in worker subprocesses, a chunk
of calls each: a crashing or hanging call is located by re-running its chunk
with tracing, counted, and the chunk continues after it.

    python scripts/fuzz_solvers.py                          # 100 000 calls over all solvers
    python scripts/fuzz_solvers.py --calls 5000 --workers 1
    python scripts/fuzz_solvers.py --solvers f_l_9pt e_l_6pt --calls 2000
    python scripts/fuzz_solvers.py --replay f_l1l2_9pt 1234  # one call, input printed

Exit status 0 iff there are no crashes, hangs, exceptions, non-finite outputs
or excess solutions.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
import zlib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from adversarial import SOLVER_KINDS, solver_input  # noqa: E402

from radialinit import solvers  # noqa: E402

KINDS = tuple(SOLVER_KINDS)
FAILURES = ("crash", "hang", "exception", "non_finite", "too_many")
EXAMPLES_KEPT = 5


def make_input(name: str, index: int, seed: int):
    kind = KINDS[index % len(KINDS)]
    rng = np.random.default_rng([seed, zlib.crc32(name.encode()), index])
    return kind, *solver_input(solvers.SOLVERS[name], kind, rng)


def check_call(name: str, x1, x2) -> tuple[str | None, float, int]:
    """(failure or None, seconds, number of solutions) of one call."""
    fn = getattr(solvers, name)
    t0 = time.perf_counter()
    try:
        sols = fn(x1, x2)
    except Exception as e:  # any exception on finite, well-shaped input breaks the contract
        return f"exception: {type(e).__name__}: {e}", time.perf_counter() - t0, 0
    dt = time.perf_counter() - t0
    for s in sols:
        if not (np.all(np.isfinite(s.M)) and np.isfinite(s.lambda1) and np.isfinite(s.lambda2)):
            return "non_finite", dt, len(sols)
    if len(sols) > solvers.SOLVERS[name].max_solutions:
        return "too_many", dt, len(sols)
    return None, dt, len(sols)


# ---------------------------------------------------------------- worker side

def run_worker(name: str, start: int, stop: int, seed: int, trace: bool) -> None:
    """Runs calls [start, stop) and prints one JSON line of per-kind statistics.
    With `trace`, prints each call index before the call (crash location)."""
    stats: dict[str, dict] = {}
    for i in range(start, stop):
        kind, x1, x2 = make_input(name, i, seed)
        if trace:
            print(i, flush=True)
        failure, dt, count = check_call(name, x1, x2)
        st = stats.setdefault(kind, {"calls": 0, "solutions": 0, "seconds": 0.0, "max_s": 0.0, "max_i": -1,
                                     "failures": []})
        st["calls"] += 1
        st["solutions"] += count
        st["seconds"] += dt
        if dt > st["max_s"]:
            st["max_s"], st["max_i"] = dt, i
        if failure:
            st["failures"].append([i, failure])
    print("RESULT " + json.dumps(stats), flush=True)


# ---------------------------------------------------------------- parent side

@dataclass
class SolverReport:
    calls: int = 0
    solutions: int = 0
    seconds: float = 0.0
    max_s: float = 0.0
    max_kind: str = ""
    max_i: int = -1
    counts: dict = field(default_factory=lambda: {f: 0 for f in FAILURES})
    examples: list = field(default_factory=list)

    def absorb(self, other: "SolverReport") -> None:
        self.calls += other.calls
        self.solutions += other.solutions
        self.seconds += other.seconds
        if other.max_s > self.max_s:
            self.max_s, self.max_kind, self.max_i = other.max_s, other.max_kind, other.max_i
        for f in FAILURES:
            self.counts[f] += other.counts[f]
        self.examples = (self.examples + other.examples)[:EXAMPLES_KEPT]

    def add_failure(self, what: str, index: int, detail: str = "") -> None:
        self.counts[what.split(":")[0]] += 1
        if len(self.examples) < EXAMPLES_KEPT:
            self.examples.append((what, index, detail))


def worker_cmd(name, start, stop, seed, trace=False):
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", name, str(start), str(stop), "--seed",
           str(seed)]
    return cmd + (["--trace"] if trace else [])


def merge(report: SolverReport, stats: dict) -> None:
    for kind, st in stats.items():
        report.calls += st["calls"]
        report.solutions += st["solutions"]
        report.seconds += st["seconds"]
        if st["max_s"] > report.max_s:
            report.max_s, report.max_kind, report.max_i = st["max_s"], kind, st["max_i"]
        for i, failure in st["failures"]:
            report.add_failure(failure, i, kind)


def run_chunk(name, start, stop, seed, timeout) -> SolverReport:
    """Runs [start, stop) in subprocesses; a call that kills or hangs its
    worker is located, counted, and skipped."""
    report = SolverReport()
    while start < stop:
        outcome = _attempt(worker_cmd(name, start, stop, seed), timeout)
        if outcome[0] == "ok":
            merge(report, outcome[1])
            return report
        traced = _attempt(worker_cmd(name, start, stop, seed, trace=True), timeout)
        if traced[0] == "ok":  # did not reproduce: count it against the chunk's first call
            merge(report, traced[1])
            report.add_failure(outcome[0], start, f"not reproducible under tracing; {outcome[2]}")
            return report
        what, out, note = traced
        lines = [ln for ln in out.split() if ln.isdigit()]
        bad = int(lines[-1]) if lines else start
        if bad > start:  # the calls before the bad one, counted like any other
            report.absorb(run_chunk(name, start, bad, seed, timeout))
        report.calls += 1
        report.add_failure(what, bad, f"{make_input(name, bad, seed)[0]}; {note}")
        start = bad + 1
    return report


def _attempt(cmd, timeout):
    """("ok", stats) or (failure, stdout, note) of one worker run."""
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        out = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
        return "hang", out, f"no return within {timeout:g} s"
    result = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
    if proc.returncode == 0 and result:
        return "ok", json.loads(result[-1][len("RESULT "):])
    err = proc.stderr.strip().splitlines()
    return "crash", proc.stdout, f"exit status {proc.returncode}" + (f", {err[-1]}" if err else "")


def print_report(reports: dict[str, SolverReport], seed: int, wall: float) -> int:
    cols = ("calls", *FAILURES)
    head = f"{'solver':<18}" + "".join(f"{c:>11}" for c in cols) + f"{'sols/call':>10}{'mean ms':>9}{'max ms':>9}  worst kind"
    print(head)
    print("-" * len(head))
    total = SolverReport()
    for name, r in reports.items():
        total.absorb(r)
        mean_ms = 1e3 * r.seconds / max(r.calls, 1)
        print(f"{name:<18}{r.calls:>11}" + "".join(f"{r.counts[f]:>11}" for f in FAILURES)
              + f"{r.solutions / max(r.calls, 1):>10.2f}{mean_ms:>9.3f}{1e3 * r.max_s:>9.2f}  {r.max_kind} (i={r.max_i})")
    print("-" * len(head))
    print(f"{'TOTAL':<18}{total.calls:>11}" + "".join(f"{total.counts[f]:>11}" for f in FAILURES)
          + f"{'':>10}{'':>9}{1e3 * total.max_s:>9.2f}")
    print(f"input kinds ({len(KINDS)}): {', '.join(KINDS)}")
    print(f"seed {seed}, wall time {wall:.1f} s")
    failed = False
    for name, r in reports.items():
        for what, i, detail in r.examples:
            failed = True
            print(f"FAIL {name} call {i}: {what} [{detail}]  -> "
                  f"python scripts/fuzz_solvers.py --replay {name} {i} --seed {seed}")
    failed = failed or any(total.counts[f] for f in FAILURES)
    print("RESULT:", "FAIL" if failed else "PASS (0 crashes, 0 hangs, 0 exceptions, 0 non-finite outputs)")
    return 1 if failed else 0


def replay(name: str, index: int, seed: int) -> int:
    kind, x1, x2 = make_input(name, index, seed)
    np.set_printoptions(precision=17, linewidth=200)
    print(f"kind {kind!r}\nx1 = np.{x1!r}\nx2 = np.{x2!r}\nradialinit.solvers.{name}(x1, x2)")
    sys.stdout.flush()
    failure, dt, count = check_call(name, x1, x2)
    print(f"-> {count} solutions in {1e3 * dt:.3f} ms; {failure or 'ok'}")
    for s in getattr(solvers, name)(x1, x2) if failure != "exception" else []:
        print(s.lambda1, s.lambda2, s.M.ravel().tolist())
    return 1 if failure else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--calls", type=int, default=100_000, help="total solver calls, split evenly over the solvers")
    ap.add_argument("--solvers", nargs="+", default=None, help="subset of the table (default: all)")
    ap.add_argument("--workers", type=int, default=2, help="worker subprocesses run at once")
    ap.add_argument("--chunk", type=int, default=1000, help="calls per worker subprocess")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per chunk before it counts as a hang")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path, default=None, help="also write the per-solver report here")
    ap.add_argument("--worker", nargs=3, metavar=("NAME", "START", "STOP"), help=argparse.SUPPRESS)
    ap.add_argument("--trace", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--replay", nargs=2, metavar=("NAME", "INDEX"), help="re-run one call and print its input")
    args = ap.parse_args(argv)
    if args.worker:
        name, start, stop = args.worker
        run_worker(name, int(start), int(stop), args.seed, args.trace)
        return 0
    if args.replay:
        return replay(args.replay[0], int(args.replay[1]), args.seed)
    names = args.solvers or list(solvers.SOLVERS)
    unknown = [n for n in names if n not in solvers.SOLVERS]
    if unknown:
        ap.error(f"unknown solver(s) {unknown}; known: {', '.join(solvers.SOLVERS)}")
    per_solver = math.ceil(args.calls / len(names))
    reports = {n: SolverReport() for n in names}
    jobs = [(n, a, min(a + args.chunk, per_solver)) for n in names for a in range(0, per_solver, args.chunk)]
    print(f"{len(names)} solvers x {per_solver} calls in {len(jobs)} chunks, {args.workers} workers", flush=True)
    t0 = time.perf_counter()
    with ThreadPoolExecutor(args.workers) as pool:
        for (name, _, _), part in zip(jobs, pool.map(lambda j: run_chunk(*j, args.seed, args.timeout), jobs)):
            reports[name].absorb(part)
    status = print_report(reports, args.seed, time.perf_counter() - t0)
    if args.json:
        args.json.write_text(json.dumps({n: vars(r) for n, r in reports.items()}, indent=1))
    return status


if __name__ == "__main__":
    sys.exit(main())
