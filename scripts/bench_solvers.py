#!/usr/bin/env python3
"""Speed and numerical stability of every solver in the C++ table.

For each solver (radialinit.solvers.SOLVERS, so new solvers appear by
themselves):

* µs per solve through the batch entry point: the median over chunks of the
  per-solve time, >= 2000 noise-free instances; in the same run the time of
  ``numpy.linalg.eigvals`` on a random 24 × 24 matrix and on a random S × S
  matrix, S the solver's maximal number of solutions (the size of its action
  matrix), and the ratios to both; with ``--repeats R`` the whole side-by-side
  timing runs R times and each ratio is the median with its range (the host's
  noise, made visible). numpy runs single-threaded (BLAS threads
  are set to 1 before numpy is imported), as the C++ solvers do.
* stability over ``--instances`` noise-free instances with λ1, λ2 uniform in
  [-0.8, 0.1] (equal for single-λ solvers; calibrated instances for E
  solvers): log10 relative λ error of the closest solution (tests/solver_metrics.py),
  median, 95th percentile, fraction above 1e-6, and the histogram of the
  number of real solutions.
* noise: at σ = 1 px (the default protocol geometry, ``--noise-instances``
  instances) the median and 95th percentile of |Δλ| (the larger of the two) of
  the closest solution, from a minimal sample and, for solvers that take more
  points (least squares), from 30, 50 and 100 points, with the µs per solve.
* PNG figures in ``--out``: per solver the log10 λ error histogram (the
  seed's Figs. 3–4 at zero noise) and the real-solution counts (its Fig. 2),
  and all solvers' error histograms overlaid.

Extra figures per solver: a file ``scripts/bench_figures_<topic>.py`` that
defines ``FIGURES = {"solver_name": [function, ...]}``, each function taking
``(run: SolverRun, out_dir: pathlib.Path)`` and returning the paths it wrote,
is picked up automatically.

Usage: ``python scripts/bench_solvers.py [--solvers a,b] [--instances N] [--quick]``.
The markdown table it prints is what the README's benchmark section shows.
The default build has the public solvers only; the benchmark-only variants
(``f_l1l2_9pt_std``, ``e_l_6pt_seed``, ...) need a build with
``pip install . -Ccmake.define.RADIALINIT_BENCHMARK_VARIANTS=ON`` (or
``cmake -DRADIALINIT_BENCHMARK_VARIANTS=ON`` on a build dir); ``--solvers``
naming a missing one stops with that message.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # before numpy is imported: a single-threaded reference

import argparse
import importlib.util
import json
import logging
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from radialinit import solvers, synthetic

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from solver_metrics import ClosestErrors, closest_errors, quantiles  # noqa: E402

log = logging.getLogger("bench_solvers")
LAMBDA_RANGE = (-0.8, 0.1)
CHUNK = 100
NOISE_PX = 1.0
NOISE_LAMBDAS = (-0.2, -0.3)  # as the seed's Fig. 3; the single-λ solvers get -0.3 (its Fig. 7)
NOISE_SIZES = (30, 50, 100)


@dataclass
class SolverRun:
    """Everything measured for one solver; what extra-figure functions receive."""

    spec: solvers.SolverSpec
    x1s: np.ndarray
    x2s: np.ndarray
    gts: list
    counts: np.ndarray
    matrices: np.ndarray
    lambdas: np.ndarray
    errors: ClosestErrors
    timing: dict[str, float]

    @property
    def name(self) -> str:
        return self.spec.name

    def stability(self) -> dict[str, float]:
        q = quantiles(self.errors.log10_lambda)
        return {
            "median_log10": q["median"],
            "p95_log10": q["p95"],
            "frac_above_1e-6": float(np.mean(self.errors.log10_lambda > -6)),
            "frac_no_solution": float(np.mean(self.counts == 0)),
            "mean_real_solutions": float(np.mean(self.counts)),
        }


def time_interleaved(name: str, x1s: np.ndarray, x2s: np.ndarray, timing_instances: int,
                     ref_sizes: dict[str, int], rng: np.random.Generator) -> dict[str, float]:
    """µs per solve (batch call on chunks of CHUNK instances) and µs per
    numpy.linalg.eigvals call of each reference size; each chunk of the solver
    is followed by a chunk of every reference, so all see the same machine
    load. Medians over chunks, after one warm-up round."""
    n = min(timing_instances, len(x1s)) // CHUNK
    refs = {key: rng.standard_normal((CHUNK, size, size)) for key, size in ref_sizes.items()}
    samples: dict[str, list[float]] = {"solve_us": [], **{key: [] for key in refs}}
    for c in [0] + list(range(n)):
        a, b = x1s[c * CHUNK : (c + 1) * CHUNK], x2s[c * CHUNK : (c + 1) * CHUNK]
        t0 = time.perf_counter()
        solvers.batch(name, a, b)
        samples["solve_us"].append(time.perf_counter() - t0)
        for key, mats in refs.items():
            t0 = time.perf_counter()
            for m in mats:
                np.linalg.eigvals(m)
            samples[key].append(time.perf_counter() - t0)
    return {key: 1e6 * float(np.median(v[1:])) / CHUNK for key, v in samples.items()}


_instance_cache: dict[tuple, tuple] = {}


def instances(spec: solvers.SolverSpec, count: int, seed: int):
    key = (spec.num_points, spec.single_lambda, spec.essential, count, seed)
    if key not in _instance_cache:
        log.info("generating %d instances of %d points for %s", count, spec.num_points, spec.name)
        _instance_cache[key] = synthetic.minimal_instances(
            spec.num_points, count, lambda1=LAMBDA_RANGE,
            lambda2=None if spec.single_lambda else LAMBDA_RANGE,
            calibrated=spec.essential, seed=seed,
        )
    return _instance_cache[key]


def repeated_timing(name: str, x1s, x2s, timing_instances: int, ref_sizes: dict[str, int], repeats: int,
                    rng: np.random.Generator) -> dict[str, float]:
    """time_interleaved `repeats` times: the median of each time, and of each
    ratio to a reference with its range over the repeats (``<key>_ratio``,
    ``<key>_ratio_min``, ``<key>_ratio_max``)."""
    runs = [time_interleaved(name, x1s, x2s, timing_instances, ref_sizes, rng) for _ in range(repeats)]
    out = {key: float(np.median([r[key] for r in runs])) for key in runs[0]}
    for key in ref_sizes:
        ratios = [r["solve_us"] / r[key] for r in runs]
        out |= {f"{key}_ratio": float(np.median(ratios)), f"{key}_ratio_min": min(ratios),
                f"{key}_ratio_max": max(ratios)}
    return out


def run_solver(spec: solvers.SolverSpec, count: int, timing_instances: int, seed: int,
               repeats: int = 1) -> SolverRun:
    x1s, x2s, gts = instances(spec, max(count, timing_instances), seed)
    rng = np.random.default_rng(seed)
    timing = repeated_timing(spec.name, x1s, x2s, timing_instances,
                             {"eig24_us": 24, "eigS_us": spec.max_solutions}, repeats, rng)
    counts, mats, lams = solvers.batch(spec.name, x1s[:count], x2s[:count])
    errors = closest_errors(counts, mats, lams, gts[:count], essential=spec.essential)
    return SolverRun(spec, x1s[:count], x2s[:count], gts[:count], counts, mats, lams, errors, timing)


# ---------------------------------------------------------------- figures


def _error_values(run: SolverRun) -> np.ndarray:
    e = run.errors.log10_lambda
    return e[np.isfinite(e)]


ERROR_BINS = np.arange(-17.0, 2.01, 0.25)


def figure_stability(run: SolverRun, out_dir: Path) -> list[Path]:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.hist(np.clip(_error_values(run), ERROR_BINS[0], ERROR_BINS[-1]), bins=ERROR_BINS, color="tab:blue")
    ax.axvline(-6, color="gray", ls="--", lw=1)
    s = run.stability()
    ax.set(xlabel="log10 relative error of λ (closest solution)", ylabel="instances",
           title=f"{run.name}: {len(run.counts)} noise-free instances, median {s['median_log10']:.1f}, "
                 f"no solution {100 * s['frac_no_solution']:.2f}%")
    ax.title.set_fontsize(9)
    fig.tight_layout()
    path = out_dir / f"{run.name}_stability.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


def figure_real_solutions(run: SolverRun, out_dir: Path) -> list[Path]:
    import matplotlib.pyplot as plt

    S = run.spec.max_solutions
    hist = np.bincount(run.counts, minlength=S + 1)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.bar(np.arange(S + 1), hist / len(run.counts), color="tab:green")
    ax.set(xlabel="number of real solutions", ylabel="fraction of instances",
           title=f"{run.name}: real solutions (at most {S})")
    fig.tight_layout()
    path = out_dir / f"{run.name}_real_solutions.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


def figure_all_stability(runs: list[SolverRun], out_dir: Path) -> Path:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for run in runs:
        ax.hist(np.clip(_error_values(run), ERROR_BINS[0], ERROR_BINS[-1]), bins=ERROR_BINS,
                histtype="step", lw=1.5, label=run.name)
    ax.axvline(-6, color="gray", ls="--", lw=1)
    ax.set(xlabel="log10 relative error of λ (closest solution)", ylabel="instances",
           title="numerical stability, noise-free, λ in [-0.8, 0.1]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = out_dir / "stability_all.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def load_extra_figures() -> dict[str, list]:
    """FIGURES of every scripts/bench_figures_*.py, merged per solver name."""
    extra: dict[str, list] = {}
    for path in sorted(Path(__file__).parent.glob("bench_figures_*.py")):
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        for name, fns in getattr(module, "FIGURES", {}).items():
            extra.setdefault(name, []).extend(fns)
    return extra


FIGURES = [figure_stability, figure_real_solutions]

# ---------------------------------------------------------------- report


def ratio_cell(t: dict[str, float], key: str) -> str:
    """The median ratio, with its range when the timing was repeated."""
    lo, hi = t[f"{key}_ratio_min"], t[f"{key}_ratio_max"]
    return f"{t[f'{key}_ratio']:.2f}" + (f" ({lo:.2f}–{hi:.2f})" if hi > lo else "")


def markdown_table(runs: list[SolverRun]) -> str:
    head = ("| solver | points | max sol. | µs / solve | eigvals 24×24 µs | ratio | eigvals S×S µs | ratio "
            "| median log10 err | p95 log10 err | err > 1e-6 | no solution | mean real sol. |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in runs:
        t, s = r.timing, r.stability()
        pts = f"{r.spec.num_points}+" if r.spec.least_squares else str(r.spec.num_points)
        lines.append(
            f"| `{r.name}` | {pts} | {r.spec.max_solutions} | {t['solve_us']:.1f} | {t['eig24_us']:.1f} "
            f"| {ratio_cell(t, 'eig24_us')} | {t['eigS_us']:.1f} | {ratio_cell(t, 'eigS_us')} "
            f"| {s['median_log10']:.1f} | {s['p95_log10']:.1f} | {100 * s['frac_above_1e-6']:.2f}% "
            f"| {100 * s['frac_no_solution']:.2f}% | {s['mean_real_solutions']:.2f} |"
        )
    return "\n".join(lines)


def noise_rows(spec: solvers.SolverSpec, count: int, seed: int) -> list[str]:
    """Markdown rows: |Δλ| of the closest solution at σ = NOISE_PX for each point count."""
    rows = []
    sizes = [spec.num_points] + ([n for n in NOISE_SIZES if n > spec.num_points] if spec.least_squares else [])
    for n in sizes:
        lam1, lam2 = (NOISE_LAMBDAS[1], None) if spec.single_lambda else NOISE_LAMBDAS
        x1s, x2s, gts = synthetic.minimal_instances(n, count, lambda1=lam1, lambda2=lam2,
                                                    noise_px=NOISE_PX, calibrated=spec.essential, seed=seed + n)
        t0 = time.perf_counter()
        result = solvers.batch(spec.name, x1s, x2s)
        us = 1e6 * (time.perf_counter() - t0) / count
        q = quantiles(closest_errors(*result, gts, essential=spec.essential).abs_lambda)
        lam = f"{lam1}" if spec.single_lambda else f"{lam1}, {lam2}"
        rows.append(f"| `{spec.name}` | {n} | {lam} | {q['median']:.4f} | {q['p95']:.4f} | {us:.1f} |")
    return rows


def noise_table(names: list[str], count: int, seed: int) -> str:
    head = "| solver | points | λ | median abs λ err | p95 abs λ err | µs / solve |"
    lines = [f"Noise: σ = {NOISE_PX} px on both images, {count} instances of the default protocol per row.",
             "", head, "|" + "---|" * (head.count("|") - 1)]
    for name in names:
        lines += noise_rows(solvers.SOLVERS[name], count, seed)
    return "\n".join(lines)


def solution_count_lines(runs: list[SolverRun]) -> str:
    lines = []
    for r in runs:
        hist = np.bincount(r.counts, minlength=r.spec.max_solutions + 1)
        parts = [f"{k}: {100 * v / len(r.counts):.1f}%" for k, v in enumerate(hist) if v]
        lines.append(f"- `{r.name}` real solutions: " + ", ".join(parts))
    return "\n".join(lines)


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--solvers", default="", help="comma-separated subset (default: all in the table)")
    p.add_argument("--instances", type=int, default=10000, help="noise-free instances for stability")
    p.add_argument("--timing-instances", type=int, default=2000, help="instances timed (>= 2000 for the README)")
    p.add_argument("--out", type=Path, default=Path("bench_out/solvers"), help="directory for PNGs and results")
    p.add_argument("--repeats", type=int, default=1,
                   help="repeat the side-by-side timing; ratios are then medians with their range")
    p.add_argument("--noise-instances", type=int, default=1000, help="instances per row of the σ = 1 px table")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--quick", action="store_true", help="smoke run: 300 instances, 300 timed")
    args = p.parse_args(argv)
    if args.quick:
        args.instances, args.timing_instances, args.noise_instances = 300, 300, 100
    names = [n for n in args.solvers.split(",") if n] or list(solvers.SOLVERS)
    try:
        solvers.require(names)
    except ValueError as e:
        p.error(str(e))
    if args.instances < 1 or args.timing_instances < CHUNK or args.repeats < 1:
        p.error(f"--instances and --repeats must be >= 1 and --timing-instances >= {CHUNK}")
    args.names = names
    return args


def main(argv=None) -> int:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    args = parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    extra = load_extra_figures()
    runs = []
    for name in args.names:
        log.info("benchmarking %s", name)
        run = run_solver(solvers.SOLVERS[name], args.instances, args.timing_instances, args.seed, args.repeats)
        for fn in FIGURES + extra.get(name, []):
            fn(run, args.out)
        runs.append(run)
    figure_all_stability(runs, args.out)

    header = (
        f"Solvers: {args.timing_instances // CHUNK * CHUNK} noise-free instances timed through the batch entry point "
        f"(median over chunks of {CHUNK}), single-threaded C++; reference numpy.linalg.eigvals timed in the "
        f"same run with OPENBLAS/OMP/MKL_NUM_THREADS=1 (includes numpy's per-call overhead); S = the solver's "
        f"maximal number of solutions. Stability: {args.instances} noise-free instances, λ uniform in "
        f"{list(LAMBDA_RANGE)} (normalized; calibrated for E solvers), log10 relative λ error of the closest "
        f"solution (absolute where λ = 0). Seed {args.seed}."
    )
    noise = noise_table(args.names, args.noise_instances, args.seed) if args.noise_instances > 0 else ""
    report = "\n\n".join([header, markdown_table(runs), solution_count_lines(runs), noise])
    print(report)
    (args.out / "results.md").write_text(report + "\n")
    (args.out / "results.json").write_text(json.dumps(
        {r.name: {**r.timing, **r.stability(),
                  "real_solutions": np.bincount(r.counts, minlength=r.spec.max_solutions + 1).tolist()}
         for r in runs}, indent=2))
    log.info("figures and results in %s", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
