"""Throughput of many two-view estimations: estimate_two_view in a Python loop
vs. estimate_two_view_many on 1 and 2 C++ threads (GIL released), same run.

    python scripts/bench_two_view_many.py [--pairs 64] [--matches 500] [--threads 1,2] [--repeats 3]

The pairs are synthetic (radialinit.synthetic.make_two_view: `--matches`
matches, 80% true, sigma = 0.5 px), a quarter each of f_l and f_l1l2 with
method="ransac" and "kernel_voting", default solvers and settings, seed i for
pair i. Every timing is the median of `--repeats` runs; the batch results are
checked bit-identical (lambda, inlier mask) to the sequential ones. Prints
pairs per second, the ratios to the sequential loop and CPU/wall time (the
cores actually obtained: on a machine shared with other jobs, 2 threads only
help as far as a second core is free).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from radialinit.synthetic import make_two_view
from radialinit.two_view import estimate_two_view, estimate_two_view_many

KINDS = [("f_l", "ransac"), ("f_l1l2", "ransac"), ("f_l", "kernel_voting"), ("f_l1l2", "kernel_voting")]


def make_problems(num_pairs: int, num_matches: int) -> list[dict]:
    problems = []
    for i in range(num_pairs):
        model, method = KINDS[i % len(KINDS)]
        p = make_two_view(num_matches, inlier_ratio=0.8, lambda1=-0.2, lambda2=-0.3 if model == "f_l1l2" else None,
                          noise_px=0.5, seed=1000 + i)
        problems.append(dict(x1_px=p.x1_px, x2_px=p.x2_px, image_size1=p.image_size, model=model, method=method,
                             seed=i))
    return problems


def timed(fn, repeats: int):
    """(median wall s, min, max, median process CPU s / wall s, last output)."""
    times, busy, out = [], [], None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        times.append(time.perf_counter() - t0)
        busy.append((time.process_time() - c0) / times[-1])
    return statistics.median(times), min(times), max(times), statistics.median(busy), out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pairs", type=int, default=64)
    ap.add_argument("--matches", type=int, default=500)
    ap.add_argument("--threads", default="1,2", help="comma-separated thread counts for estimate_two_view_many")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    threads = [int(t) for t in args.threads.split(",")]

    problems = make_problems(args.pairs, args.matches)
    print(f"{args.pairs} pairs x {args.matches} matches ({', '.join(f'{m}/{k}' for m, k in KINDS)}), "
          f"median of {args.repeats}, {os.cpu_count()} cores visible")
    seq_t, seq_lo, seq_hi, seq_busy, ref = timed(lambda: [estimate_two_view(**p) for p in problems], args.repeats)
    rows = [("estimate_two_view loop", seq_t, seq_lo, seq_hi, seq_busy)]
    for nt in threads:
        t, lo, hi, busy, out = timed(lambda: estimate_two_view_many(problems, num_threads=nt), args.repeats)
        for a, b in zip(out, ref):
            assert a.lambda1 == b.lambda1 and a.lambda2 == b.lambda2, "batch result differs from the single call"
            np.testing.assert_array_equal(a.inlier_mask, b.inlier_mask)
        rows.append((f"estimate_two_view_many, {nt} thread{'s' if nt > 1 else ''}", t, lo, hi, busy))
    print(f"{'':38s} {'time s':>8s} {'(min-max)':>15s} {'pairs/s':>9s} {'vs loop':>8s} {'cpu/wall':>9s}")
    for name, t, lo, hi, busy in rows:
        print(f"{name:38s} {t:8.3f} {f'({lo:.3f}-{hi:.3f})':>15s} {args.pairs / t:9.1f} {seq_t / t:7.2f}x "
              f"{busy:9.2f}")
    try:
        load = " load average %.2f %.2f %.2f" % os.getloadavg()
    except OSError:
        load = ""
    print(f"(cpu/wall: process CPU time over wall time, ~ cores actually used;{load})")
    print(f"successes: {sum(r.success for r in ref)}/{len(ref)}; "
          f"summed per-pair runtime_s of the loop: {sum(r.runtime_s for r in ref):.3f} s")


if __name__ == "__main__":
    main()
