"""How the solvers degrade on near-degenerate input (issue 4, item 5).

    python scripts/bench_degenerate.py [--count 200] [--solvers e_l_6pt,f_l_8pt]

Five sweeps towards a degenerate configuration, each from a generic scene
(random small rotation, points 2–4 units deep, one shared λ = -0.3 unless
swept; calibrated = normalized coordinates, focal 1, so the ground truth is
E = [t]x R for both solvers):

  planar       out-of-plane depth spread of the points, 1 → 0 (exactly planar)
  baseline     length of the translation, 0.5 → 0 (pure rotation)
  lambda       the true λ, -0.3 → 0 (exactly undistorted)
  centre       radius of the image disc holding every point, 1 → 0.001
  rotation     the rotation angle (rad), 0.3 → 0 (pure translation: F = [t]x,
               F33 = 0, the chart singularity of the F33 = 1 solvers)

Any solver of the table runs (the two-λ ones get λ1 = λ2). The benchmark-only
variants need a build with ``pip install . -Ccmake.define.RADIALINIT_BENCHMARK_VARIANTS=ON``
(or ``cmake -DRADIALINIT_BENCHMARK_VARIANTS=ON`` on a build dir); naming a
missing one stops with that message.

For every level: median log10 λ error of the closest solution (relative,
absolute at λ = 0; tests/solver_metrics.py), the fraction above 1e-6, the
fraction of instances without any solution, and the number of non-finite
outputs (must be 0). Table to stdout and bench_out/e6f8/degenerate.md, one
PNG per solver in bench_out/e6f8.
"""

from __future__ import annotations

import argparse
import logging
import sys
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from radialinit import solvers  # noqa: E402
from radialinit.division import distort  # noqa: E402
from radialinit.synthetic import canonical, rotation_matrix, skew  # noqa: E402
from solver_metrics import closest_errors  # noqa: E402

OUT = ROOT / "bench_out" / "e6f8"
log = logging.getLogger("bench_degenerate")


@dataclass
class Truth:
    """Ground truth with the attributes solver_metrics.ground_truth reads."""

    E: np.ndarray
    lam: float

    @property
    def F(self):
        return self.E

    @property
    def lambda1_c(self):
        return self.lam

    lambda2_c = lambda1_n = lambda2_n = lambda1_c


def scene(n, rng, *, thickness=1.0, baseline=0.5, lam=-0.3, radius=1.0, angle=None):
    """`n` correspondences of points whose undistorted images fill a disc of
    `radius` in camera 1, at depth 3 ± thickness on a tilted plane; the rotation
    angle is random in [0.05, 0.3] unless given."""
    while True:
        a, b = rng.uniform(-0.3, 0.3, size=2)
        u = rng.uniform(-1.0, 1.0, size=(4 * n, 2))
        u = u[np.hypot(u[:, 0], u[:, 1]) < 1.0][:n]
        depth = 3.0 + a * u[:, 0] + b * u[:, 1] + thickness * rng.uniform(-1.0, 1.0, size=len(u))
        X = np.column_stack([radius * u * depth[:, None] / 1.5, depth])
        R = rotation_matrix(rng.normal(size=3), rng.uniform(0.05, 0.3) if angle is None else angle)
        d = rng.normal(size=3)
        t = baseline * d / np.linalg.norm(d)
        X2 = X @ R.T + t
        if len(u) == n and np.all(X2[:, 2] > 0.1):
            break
    x1 = distort(X[:, :2] / X[:, 2:], lam)
    x2 = distort(X2[:, :2] / X2[:, 2:], lam)
    E = skew(t) @ R if baseline > 0 else skew(d) @ R  # pure rotation: any E with this R
    return x1, x2, Truth(canonical(E), lam)


SWEEPS = {
    "planar": ("thickness", [1.0, 0.1, 1e-2, 1e-3, 1e-4, 0.0]),
    "baseline": ("baseline", [0.5, 0.05, 5e-3, 5e-4, 5e-6, 0.0]),
    "lambda": ("lam", [-0.3, -0.03, -3e-3, -3e-4, -3e-6, 0.0]),
    "centre": ("radius", [1.0, 0.3, 0.1, 0.03, 0.01, 1e-3]),
    "rotation": ("angle", [0.3, 0.1, 0.03, 0.01, 1e-3, 0.0]),
}


def run_level(name, npts, count, seed, **kwargs):
    rng = np.random.default_rng(seed)
    data = [scene(npts, rng, **kwargs) for _ in range(count)]
    x1s = np.array([d[0] for d in data])
    x2s = np.array([d[1] for d in data])
    counts, mats, lams = solvers.batch(name, x1s, x2s)
    spec = solvers.SOLVERS[name]
    err = closest_errors(counts, mats, lams, [d[2] for d in data], essential=spec.essential)
    nonfinite = sum(int(not (np.isfinite(mats[b, :n]).all() and np.isfinite(lams[b, :n]).all()))
                    for b, n in enumerate(counts))
    e = err.log10_lambda
    return {"median": float(np.median(e)), "fail": float(np.mean(e > -6)),
            "none": float(np.mean(counts == 0)), "nonfinite": nonfinite}


def plot(name, results, path):
    fig, axes = plt.subplots(1, len(SWEEPS), figsize=(4 * len(SWEEPS), 3.4), sharey=True)
    for ax, (kind, (param, levels)) in zip(axes, SWEEPS.items()):
        med = [results[kind][k]["median"] for k in range(len(levels))]
        ax.plot(range(len(levels)), np.clip(med, -17, 3), "o-")
        ax.axhline(-6, color="gray", ls="--", lw=1)
        ax.set_xticks(range(len(levels)), [f"{v:g}" for v in levels], fontsize=8)
        ax.set(xlabel=param, title=kind)
    axes[0].set_ylabel("median log10 λ error (closest)")
    fig.suptitle(f"{name}: accuracy towards degenerate input")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=200, help="instances per level")
    ap.add_argument("--solvers", default="e_l_6pt,f_l_8pt")
    args = ap.parse_args(argv)
    try:
        solvers.require(args.solvers.split(","))
    except ValueError as e:
        ap.error(str(e))
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    OUT.mkdir(parents=True, exist_ok=True)
    lines = []
    for name in args.solvers.split(","):
        npts = solvers.SOLVERS[name].num_points
        results = {}
        lines += [f"### {name} ({args.count} instances per level)", "",
                  "| sweep | value | median log10 λ err | fail > 1e-6 | no solution | non-finite |",
                  "|---|---|---|---|---|---|"]
        for s, (kind, (param, levels)) in enumerate(SWEEPS.items()):
            results[kind] = []
            for k, v in enumerate(levels):
                r = run_level(name, npts, args.count, 1000 * s + k, **{param: v})
                results[kind].append(r)
                lines.append(f"| {kind} | {param} = {v:g} | {r['median']:.2f} | {100 * r['fail']:.1f}% | "
                             f"{100 * r['none']:.1f}% | {r['nonfinite']} |")
        lines.append("")
        plot(name, results, OUT / f"{name}_degenerate.png")
    text = "\n".join(lines)
    print(text)
    (OUT / "degenerate.md").write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
