"""Gröbner-basis solver report (issue 3; issue 4 adds its problems to CONFIGS).

    python scripts/bench_groebner.py [--count 10000] [--noise-count 200] [--problem NAME]

Needs the benchmark-only solver variants, which the default build leaves out:
build them with

    pip install . -Ccmake.define.RADIALINIT_BENCHMARK_VARIANTS=ON
    # or, in a CMake build dir: cmake -DRADIALINIT_BENCHMARK_VARIANTS=ON build && cmake --build build

(the script stops with this message when a variant is missing).

For every template variant of every configured problem: template size (read
from the generated header), µs per solve through the batch entry point, the
ratio to numpy.linalg.eigvals of a dim × dim matrix timed in the same run
(single-threaded BLAS), median log10 relative λ error of the closest solution
and the failure rate (error > 1e-6) on noise-free instances; PNGs in
bench_out/groebner: real-solution histogram (seed Fig. 2), error histograms of
the variants in one plot (basis selection vs fixed basis), noise boxplots
(seed Fig. 3). The table also goes to bench_out/groebner/table.md.
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import logging  # noqa: E402
import re  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Callable  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from radialinit import solvers, synthetic  # noqa: E402
from solver_metrics import closest_errors  # noqa: E402

OUT = ROOT / "bench_out" / "groebner"
TEMPLATES = ROOT / "cpp" / "radialinit" / "templates"
log = logging.getLogger("bench_groebner")


@dataclass
class Config:
    """One problem: its solver variants (the first is the default), the action
    matrix size, an instance generator ``(count, lambda1, lambda2, noise_px,
    seed) -> (x1s, x2s, gts)`` and the λ pairs of the noise experiment."""

    problem: str
    variants: list
    dim: int
    instances: Callable
    wide_lambda: tuple = ((-0.8, 0.1), (-0.8, 0.1))
    noise_lambdas: tuple = ((-0.2, -0.3), (-0.01, -0.7))
    essential: bool = False


def _instances(num_points: int, calibrated: bool = False):
    """The shared protocol, synthetic.minimal_instances (lambda2 None: one shared λ)."""
    return lambda count, l1, l2, noise_px, seed: synthetic.minimal_instances(
        num_points, count, lambda1=l1, lambda2=l2, noise_px=noise_px, calibrated=calibrated, seed=seed)


CONFIGS = [
    Config("f_l1l2_9pt", ["f_l1l2_9pt", "f_l1l2_9pt_small", "f_l1l2_9pt_std", "f_l1l2_9pt_chart33",
                          "f_l1l2_9pt_small_chart32"], 24, _instances(9)),
    Config("e_l_6pt", ["e_l_6pt", "e_l_6pt_unpolished", "e_l_6pt_std", "e_l_6pt_tuned", "e_l_6pt_seed"],
           52, _instances(6, calibrated=True), wide_lambda=((-0.8, 0.1), None),
           noise_lambdas=((-0.3, -0.3),), essential=True),
    Config("f_l_8pt", ["f_l_8pt", "f_l_8pt_unpolished", "f_l_8pt_std"], 16, _instances(8),
           wide_lambda=((-0.8, 0.1), None), noise_lambdas=((-0.3, -0.3),)),
]


# The templates of the solvers with two charts (F33 = 1, then F32 = 1), or of a
# variant whose header is not named after it.
CHART_TEMPLATES = {"f_l1l2_9pt": ["f_l1l2_9pt", "f_l1l2_9pt_f32"], "f_l1l2_9pt_chart33": ["f_l1l2_9pt"],
                   "f_l1l2_9pt_small_chart32": ["f_l1l2_9pt", "f_l1l2_9pt_f32_small"]}


def template_size(variant: str) -> str:
    """The template of a variant (an ``_unpolished`` variant shares its solver's);
    ``a + b`` for the two charts."""
    sizes = []
    for name in CHART_TEMPLATES.get(variant, [variant.removesuffix("_unpolished")]):
        header = TEMPLATES / f"{name}.h"
        m = re.search(r"// (\d+) x (\d+) template", header.read_text()) if header.exists() else None
        sizes.append(f"{m.group(1)}×{m.group(2)}" if m else "?")
    return " + ".join(sizes)


def time_per_call(fn, repeats: int) -> float:
    """Best of `repeats` runs of fn(), seconds."""
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def eigvals_reference(dim: int, reps: int = 2000) -> float:
    """µs per numpy.linalg.eigvals of a random dim × dim matrix."""
    A = np.random.default_rng(0).normal(size=(reps, dim, dim))
    return time_per_call(lambda: [np.linalg.eigvals(a) for a in A], 3) / reps * 1e6


def accuracy_table(cfg: Config, count: int, time_count: int):
    x1s, x2s, gts = cfg.instances(count, *cfg.wide_lambda, 0.0, 10)
    ref = eigvals_reference(cfg.dim)
    rows, errs, counts = [], {}, {}
    for name in cfg.variants:
        res = solvers.batch(name, x1s, x2s)
        e = closest_errors(*res, gts, essential=cfg.essential)
        errs[name], counts[name] = e.log10_lambda, res[0]
        n = min(time_count, count)
        us = time_per_call(lambda: solvers.batch(name, x1s[:n], x2s[:n]), 3) / n * 1e6
        rows.append((name, template_size(name), us, us / ref, float(np.median(e.log10_lambda)),
                     float(np.mean(e.log10_lambda > -6)), float(np.mean(res[0]))))
    return ref, rows, errs, counts


def plot_real_solutions(cfg, counts, path):
    c = counts[cfg.variants[0]]
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.hist(c, bins=np.arange(-0.5, cfg.dim + 1.5, 1.0), density=True)
    ax.set(xlabel="number of real solutions", ylabel="frequency",
           title=f"{cfg.variants[0]} ({len(c)} instances)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_variants(cfg, errs, path):
    fig, ax = plt.subplots(figsize=(6, 3.8))
    bins = np.linspace(-17, 1, 73)
    for name, e in errs.items():
        ax.hist(np.clip(e, -17, 1), bins=bins, histtype="step", label=f"{name} ({template_size(name)})")
    ax.set(xlabel="log10 relative λ error (closest solution)", ylabel="instances",
           title=f"{cfg.problem}: basis selection vs fixed basis")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_noise(cfg, noise_count, path):
    sigmas = [0.0, 0.25, 0.5, 1.0, 1.5, 2.0]
    fig, axes = plt.subplots(len(cfg.noise_lambdas), 2, figsize=(9, 3.2 * len(cfg.noise_lambdas)),
                             squeeze=False)
    medians = []
    for r, (l1, l2) in enumerate(cfg.noise_lambdas):
        per = [[], []]
        for k, s in enumerate(sigmas):
            x1s, x2s, gts = cfg.instances(noise_count, l1, l2, s, 100 + 10 * r + k)
            e = closest_errors(*solvers.batch(cfg.variants[0], x1s, x2s), gts, essential=cfg.essential)
            lam = e.lambdas
            for j, truth in enumerate((l1, l2)):
                rel = np.abs(lam[:, j] - truth) / max(abs(truth), 1e-300)
                per[j].append(np.log10(np.where(np.isfinite(rel), np.maximum(rel, 1e-17), 1e2)))
            medians.append((l1, l2, s, float(np.median(e.abs_lambda))))
        for j in range(2):
            ax = axes[r, j]
            ax.boxplot(per[j], tick_labels=[f"{s:g}" for s in sigmas], sym="r+")
            ax.set(xlabel="noise σ [px]", ylabel=f"log10 rel. error of λ{j + 1}",
                   title=f"λ1 = {l1}, λ2 = {l2}")
    fig.suptitle(f"{cfg.variants[0]}: λ error vs noise ({noise_count} instances per level)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return medians


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=10000, help="noise-free instances per problem")
    ap.add_argument("--time-count", type=int, default=1000, help="instances in the timing runs")
    ap.add_argument("--noise-count", type=int, default=200, help="instances per noise level")
    ap.add_argument("--problem", choices=[c.problem for c in CONFIGS])
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    selected = [c for c in CONFIGS if not args.problem or c.problem == args.problem]
    try:
        solvers.require([v for c in selected for v in c.variants])
    except ValueError as e:
        ap.exit(2, f"bench_groebner: {e}\n")
    OUT.mkdir(parents=True, exist_ok=True)
    lines = []
    for cfg in CONFIGS:
        if args.problem and cfg.problem != args.problem:
            continue
        ref, rows, errs, counts = accuracy_table(cfg, args.count, args.time_count)
        lines += [f"### {cfg.problem} ({args.count} noise-free instances, λ in {cfg.wide_lambda}; "
                  f"eigvals {cfg.dim}×{cfg.dim} reference {ref:.1f} µs)", "",
                  "| variant | template | µs/solve | ratio to eigvals | median log10 λ err | fail > 1e-6 | mean #real |",
                  "|---|---|---|---|---|---|---|"]
        lines += [f"| {n} | {sz} | {us:.0f} | {ratio:.1f} | {med:.2f} | {100 * fail:.2f}% | {nr:.1f} |"
                  for n, sz, us, ratio, med, fail, nr in rows]
        plot_real_solutions(cfg, counts, OUT / f"{cfg.problem}_real_solutions.png")
        plot_variants(cfg, errs, OUT / f"{cfg.problem}_variants.png")
        medians = plot_noise(cfg, args.noise_count, OUT / f"{cfg.problem}_noise.png")
        lines += ["", "median |Δλ| (closest solution) vs noise: " + ", ".join(
            f"({l1}, {l2}) σ={s:g}: {m:.3g}" for l1, l2, s, m in medians), ""]
    text = "\n".join(lines)
    print(text)
    (OUT / "table.md").write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
