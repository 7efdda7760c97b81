"""Reproduce the seed paper's RANSAC experiment (Tables 1 and 2) and its
kernel-voting experiments (Figs. 5-7), with COLMAP's pinhole F as the baseline.

Protocol (seed §6.1.3): 1000 tentative matches, 0 / 10 / 20 % mismatches,
σ = 1 px on both images, τ = 1 px, 10 / 100 / 1000 samples, mean over --runs
runs of K1 (matches within τ of the best model) and K2 (correct ones among
them). Plain RANSAC (fixed number of samples, inlier counting, no LO, no
refinement) as in the paper, plus our full LO-RANSAC + refinement with the same
sample budget ("+LO"). Every cell also shows the true model's K1 on the same
data. Table 1: λ1 = λ2 = -0.3 (Fitzgibbon 9pt = f_l_9pt, Kukelova 8pt =
f_l_8pt, minimal 6pt = e_l_6pt); Table 2: λ1 = -0.2, λ2 = -0.3 (f_l1l2_16pt,
f_l1l2_12pt, f_l1l2_9pt).

    python scripts/bench_ransac.py                 # full run (100 runs)
    python scripts/bench_ransac.py --runs 10       # quicker

Outputs: tables on stdout (and bench_out/ransac/tables.md), kernel-voting
boxplots bench_out/ransac/fig5.png, fig6.png, fig7.png, a vote density
bench_out/ransac/vote_density.png, and the targets of issue 5 with PASS/FAIL.
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

import numpy as np
import pycolmap

from radialinit import _core, estimate_two_view
from radialinit.division import distort
from radialinit.solvers import SOLVERS, batch
from radialinit.synthetic import TwoViewProblem, make_two_view, rotation_matrix

log = logging.getLogger("bench_ransac")
SIZE = (1000, 1000)
TAU = 1.0
SIGMA = 1.0
MISMATCH = (0.0, 0.1, 0.2)
SAMPLES = (10, 100, 1000)

TABLE1 = dict(lambdas=(-0.3, -0.3), solvers=("f_l_9pt", "f_l_8pt", "e_l_6pt"),
              labels=("Fitzgibbon 9pt", "Kukelova 8pt", "Our minimal 6pt"))
TABLE2 = dict(lambdas=(-0.2, -0.3), solvers=("f_l1l2_16pt", "f_l1l2_12pt", "f_l1l2_9pt"),
              labels=("Linear 16pt", "Our non-minimal 12pt", "Our minimal 9pt"))
# Seed paper Tables 1 and 2: (K1, K2) per (mismatch, samples), row-major.
PAPER = {
    "f_l_9pt": ([631.44, 826.75, 873.35, 479.17, 671.42, 772.4, 302.17, 532.04, 632.1],
                [631.44, 826.75, 873.35, 479.08, 671.332, 772.36, 301.5, 531.9, 632.06]),
    "f_l_8pt": ([695.62, 835.38, 835.38, 520.84, 685.67, 773.36, 322.36, 574.65, 660.5],
                [695.62, 835.38, 835.38, 520.73, 685.6, 773.28, 321.78, 574.54, 660.36]),
    "e_l_6pt": ([787.5, 898.55, 930.88, 662.24, 780.85, 838.94, 517.98, 675.49, 719.2],
                [787.5, 898.55, 930.88, 662.07, 780.6, 838.78, 517.53, 675.22, 718.96]),
    "f_l1l2_16pt": ([316.34, 681.22, 748.03, 232.55, 415.7, 485.1, 86.48, 322.35, 328.06],
                    [316.34, 681.22, 748.03, 232.55, 415.69, 485.08, 86.459, 322.31, 328.04]),
    "f_l1l2_12pt": ([418.18, 697.93, 763.51, 242.4, 546.27, 546.27, 148.55, 414.5, 528.02],
                    [418.18, 697.93, 763.51, 242.33, 546.22, 575.56, 148.51, 414.44, 527.85]),
    "f_l1l2_9pt": ([625.03, 801.98, 845.76, 513.03, 671.77, 732.56, 342.23, 538.85, 654.86],
                   [625.03, 801.98, 845.76, 512.71, 671.67, 732.54, 341.31, 538.4, 654.65]),
}
MODEL_OF = {"f_l_9pt": "f_l", "f_l_8pt": "f_l", "e_l_6pt": "e_l",
            "f_l1l2_16pt": "f_l1l2", "f_l1l2_12pt": "f_l1l2", "f_l1l2_9pt": "f_l1l2"}


def off_axis_two_view(num_points, *, inlier_ratio, lambda1, lambda2, noise_px, seed, tilt=0.3):
    """make_two_view with camera 1 additionally turned by `tilt` rad about a random
    axis: no special alignment of the principal axes is left. (Before commit
    2907936 make_two_view had both axes fixate the cube centre, F33 = 0 exactly,
    the chart singularity of the F33 = 1 Gröbner solvers; the README tables were
    measured with this generator.)"""
    rng = np.random.default_rng(seed)
    n_true = int(round(inlier_ratio * num_points))
    base = make_two_view(3 * n_true + 50, lambda1=lambda1, lambda2=lambda2, image_size=SIZE, seed=rng)
    R1 = rotation_matrix(rng.normal(size=3), tilt)
    X1 = base.points3D @ R1.T
    with np.errstate(invalid="ignore", divide="ignore"):
        x1 = distort(X1[:, :2] / X1[:, 2:], lambda1)
    ok = np.flatnonzero((X1[:, 2] > 0.1) & np.all(np.abs(x1) < 1.0, axis=1))[:n_true]
    if len(ok) < n_true:
        raise RuntimeError("tilted camera sees too few points; lower tilt")
    s, c = base.normalization.scale, np.asarray(base.normalization.center)
    n_false = num_points - n_true
    x1_px = np.vstack([x1[ok] * s + c, rng.random((n_false, 2)) * SIZE])
    x2_px = np.vstack([base.x2_px[ok], rng.random((n_false, 2)) * SIZE])
    x1_px += rng.normal(scale=noise_px, size=x1_px.shape)
    x2_px += rng.normal(scale=noise_px, size=x2_px.shape)
    inliers = np.r_[np.ones(n_true, bool), np.zeros(n_false, bool)]
    order = rng.permutation(num_points)
    return TwoViewProblem(
        x1_px=x1_px[order], x2_px=x2_px[order], inliers=inliers[order], image_size=SIZE, focal=base.focal,
        lambda1_n=float(lambda1), lambda2_n=float(lambda2), R=base.R @ R1.T, t=base.t,
        points3D=np.vstack([X1[ok], np.full((n_false, 3), np.nan)])[order], normalization=base.normalization)


def make_data(lambdas, mismatch, run, table):
    return off_axis_two_view(1000, inlier_ratio=1.0 - mismatch, lambda1=lambdas[0], lambda2=lambdas[1],
                             noise_px=SIGMA, seed=[table, run, int(round(mismatch * 100))])


def true_k1(p):
    s = p.normalization.scale
    d = _core.epipolar_distances(p.F, p.lambda1_n, p.lambda2_n, p.x1_n, p.x2_n, s, s)
    return int(np.sum(d < TAU))


def run_ours(p, solver, samples, seed, full):
    kw = dict(model=MODEL_OF[solver], solver=solver, threshold_px=TAU, seed=seed,
              max_iterations=samples, min_iterations=samples, adaptive=False)
    if SOLVERS[solver].essential:
        kw["focal1"] = p.focal
    if full:
        res = estimate_two_view(p.x1_px, p.x2_px, SIZE, **kw)
    else:
        res = estimate_two_view(p.x1_px, p.x2_px, SIZE, scoring="ransac", local_optimization=False,
                                refine=False, **kw)
    return res


def run_colmap(p, samples, seed):
    opt = pycolmap.RANSACOptions()
    opt.max_error = TAU
    opt.min_num_trials = samples
    opt.max_num_trials = samples
    opt.random_seed = seed
    r = pycolmap.estimate_fundamental_matrix(p.x1_px, p.x2_px, opt)
    if r is None:
        return 0, 0
    m = np.asarray(r["inlier_mask"], bool)
    return int(m.sum()), int(np.sum(m & p.inliers))


def ransac_tables(args):
    """cells[(row, mismatch, samples)] = dict(k1=[...], k2=[...], true=[...], t=[...])."""
    cells = {}
    for ti, table in enumerate((TABLE1, TABLE2)):
        present = [s for s in table["solvers"] if s in SOLVERS]
        for mi, m in enumerate(MISMATCH):
            for run in range(args.runs):
                p = make_data(table["lambdas"], m, run, ti)
                tk = true_k1(p)
                for samples in SAMPLES:
                    rows = [(s, False) for s in present] + [(s, True) for s in present]
                    for solver, full in rows:
                        res = run_ours(p, solver, samples, run, full)
                        c = cells.setdefault((solver + ("+LO" if full else ""), m, samples),
                                             dict(k1=[], k2=[], true=[]))
                        c["k1"].append(res.num_inliers)
                        c["k2"].append(int(np.sum(res.inlier_mask & p.inliers)))
                        c["true"].append(tk)
                    if ti == 1:
                        k1, k2 = run_colmap(p, samples, run)
                        c = cells.setdefault(("colmap_pinhole", m, samples), dict(k1=[], k2=[], true=[]))
                        c["k1"].append(k1)
                        c["k2"].append(k2)
                        c["true"].append(tk)
            log.info("table %d, %d%% mismatches done", ti + 1, int(m * 100))
    return cells


def format_tables(cells):
    out = []
    for ti, table in enumerate((TABLE1, TABLE2)):
        lam = table["lambdas"]
        out.append(f"\n### Table {ti + 1}: λ1 = {lam[0]}, λ2 = {lam[1]} (ours / paper / true model K1)\n")
        head = "| algorithm | | " + " | ".join(f"{int(m * 100)}% mm, {s}" for m in MISMATCH for s in SAMPLES) + " |"
        out.append(head)
        out.append("|" + "---|" * (2 + len(MISMATCH) * len(SAMPLES)))
        rows = [(s, lbl) for s, lbl in zip(table["solvers"], table["labels"])]
        rows += [(s + "+LO", lbl + " +LO+ref") for s, lbl in zip(table["solvers"], table["labels"])]
        if ti == 1:
            rows.append(("colmap_pinhole", "COLMAP F (pinhole)"))
        for key, label in rows:
            if (key, 0.0, 10) not in cells:
                continue
            base = key.replace("+LO", "")
            for kk, name in ((0, "K1"), (1, "K2")):
                vals = []
                for mi, m in enumerate(MISMATCH):
                    for si, s in enumerate(SAMPLES):
                        c = cells[(key, m, s)]
                        ours = np.mean(c["k1"] if kk == 0 else c["k2"])
                        cell = f"{ours:.1f}"
                        if base in PAPER and key == base:
                            cell += f" / {PAPER[base][kk][mi * 3 + si]:.1f}"
                        if kk == 0:
                            cell += f" / {np.mean(c['true']):.1f}"
                        vals.append(cell)
                out.append(f"| {label} | {name} | " + " | ".join(vals) + " |")
    return "\n".join(out)


def pattern_ok(cells, table):
    """Paper's pattern: in every cell K1 is ordered like the sample sizes (fewer points -> more K1)."""
    present = [s for s in table["solvers"] if s in SOLVERS]
    order = sorted(present, key=lambda s: SOLVERS[s].num_points)
    bad = []
    for m in MISMATCH:
        for s in SAMPLES:
            k = [np.mean(cells[(sv, m, s)]["k1"]) for sv in order]
            if any(k[i] < k[i + 1] for i in range(len(k) - 1)):
                bad.append((int(m * 100), s, dict(zip(order, np.round(k, 1)))))
    return bad


def speed_report(args):
    """RANSAC iterations/s per solver and time per estimate. The scoring cost is
    measured inside the loop: the same 1000 plain iterations on the data and on
    the data tiled 10x (10000 correspondences, same samples' distribution)."""
    lines = ["\n### Speed (1000 plain RANSAC iterations, 20% mismatches)\n",
             "| solver | iterations/s (1000 pts) | ms / iteration | solve ms (batch call) | models / iteration "
             "| scoring µs / model / 1000 pts | scoring share of an iteration |",
             "|---|---|---|---|---|---|---|"]
    p = make_data((-0.2, -0.3), 0.2, 999, 1)
    for solver in [s for s in MODEL_OF if s in SOLVERS]:
        res = run_ours(p, solver, 1000, 0, False)
        big = make_data((-0.2, -0.3), 0.2, 999, 1)
        big.x1_px, big.x2_px = np.tile(p.x1_px, (10, 1)), np.tile(p.x2_px, (10, 1))
        res10 = run_ours(big, solver, 1000, 0, False)
        models = res.num_models / max(res.num_iterations, 1)
        score_us = max(res10.runtime_s - res.runtime_s, 0.0) / 9 / max(res.num_models, 1) * 1e6
        it_ms = res.runtime_s / res.num_iterations * 1e3
        n = SOLVERS[solver].num_points
        rng = np.random.default_rng(0)
        idx = np.stack([rng.choice(1000, n, replace=False) for _ in range(300)])
        x1, x2 = (p.x1_c, p.x2_c) if SOLVERS[solver].essential else (p.x1_n, p.x2_n)
        t0 = time.perf_counter()
        batch(solver, x1[idx], x2[idx])
        solve_ms = (time.perf_counter() - t0) / 300 * 1e3
        share = models * score_us / 1e3 / it_ms
        lines.append(f"| {solver} | {1e3 / it_ms:.0f} | {it_ms:.3f} | {solve_ms:.3f} | {models:.2f} | {score_us:.1f} "
                     f"| {share:.2f} |")
    return "\n".join(lines)


def accuracy_targets(args):
    """Median |Δλ| after refinement at σ = 1 (λ = -0.2, -0.3) and inlier recall /
    precision at 15% mismatches, with the default f_l1l2 solver and the default
    (adaptive LO-RANSAC + refinement) pipeline."""
    errs, rec1, rec3, prec1, prec3, times, iters = [], [], [], [], [], [], []
    for run in range(args.runs):
        p = off_axis_two_view(1000, inlier_ratio=0.85, lambda1=-0.2, lambda2=-0.3, noise_px=SIGMA, seed=[7, run])
        s = p.normalization.scale
        d_true = _core.epipolar_distances(p.F, p.lambda1_n, p.lambda2_n, p.x1_n, p.x2_n, s, s)
        for tau, rec, prec in ((TAU, rec1, prec1), (3 * SIGMA, rec3, prec3)):
            t0 = time.perf_counter()
            res = estimate_two_view(p.x1_px, p.x2_px, SIZE, threshold_px=tau, seed=run)
            if tau == TAU:
                times.append(time.perf_counter() - t0)
                iters.append(res.num_iterations)
                errs += [abs(res.lambda1 + 0.2), abs(res.lambda2 + 0.3)]
                ref = p.inliers & (d_true < tau)  # what the true model accepts
            else:
                ref = p.inliers
            tp = np.sum(res.inlier_mask & ref)
            rec.append(tp / ref.sum())
            prec.append(np.sum(res.inlier_mask & p.inliers) / max(res.num_inliers, 1))
    return dict(solver=res.solver, median_dlambda=float(np.median(errs)), p90_dlambda=float(np.percentile(errs, 90)),
                recall_tau1=float(np.mean(rec1)), precision_tau1=float(np.mean(prec1)),
                recall_tau3=float(np.mean(rec3)), precision_tau3=float(np.mean(prec3)),
                time_s=float(np.median(times)), iterations=float(np.median(iters)))


def kernel_voting_figures(args, out: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    noises = (0.0, 0.5, 1.0, 1.5, 2.0)
    n_est = max(5, args.runs)
    figs = [
        ("fig5", "f_l1l2_9pt", [((-0.2, -0.3), 0.9, 100, n_est), ((-0.01, -0.7), 1.0, 50, 2 * n_est)]),
        ("fig6", "f_l1l2_12pt", [((-0.2, -0.3), 0.9, 100, n_est), ((-0.01, -0.7), 1.0, 50, 2 * n_est)]),
        ("fig7", "e_l_6pt", [((-0.3, -0.3), 1.0, 200, max(5, n_est // 2))]),
    ]
    summary = []
    for name, solver, configs in figs:
        if solver not in SOLVERS:
            summary.append(f"{name}: {solver} not built, skipped")
            continue
        single = SOLVERS[solver].single_lambda
        fig, axes = plt.subplots(len(configs), 1 if single else 2, figsize=(9, 3.6 * len(configs)), squeeze=False)
        for ci, (lam, ratio, K, reps) in enumerate(configs):
            est = {nz: [] for nz in noises}
            for nz in noises:
                for r in range(reps):
                    p = off_axis_two_view(1000, inlier_ratio=ratio, lambda1=lam[0], lambda2=lam[1], noise_px=nz,
                                          seed=[int(name[-1]), ci, int(nz * 10), r])
                    kw = dict(focal1=p.focal) if SOLVERS[solver].essential else {}
                    res = estimate_two_view(p.x1_px, p.x2_px, SIZE, model=MODEL_OF[solver], solver=solver,
                                            method="kernel_voting", voting_samples=K, max_iterations=1,
                                            min_iterations=0, refine=False, local_optimization=False, seed=r, **kw)
                    est[nz].append((res.vote_lambda1, res.vote_lambda2))
            for k in range(1 if single else 2):
                ax = axes[ci, k]
                ax.boxplot([np.array(est[nz])[:, k] for nz in noises])
                ax.set_xticks(range(1, len(noises) + 1), [f"{nz:g}" for nz in noises])
                ax.axhline(lam[k], color="green")
                ax.set_xlabel("noise σ [px]")
                ax.set_ylabel(f"voted λ{k + 1}" if not single else "voted λ")
                ax.set_title(f"{solver}: λ=({lam[0]}, {lam[1]}), {int(ratio * 100)}% inliers, K={K}, {reps} est.",
                             fontsize=8)
            med = {nz: np.median(np.array(est[nz]), axis=0).round(4).tolist() for nz in noises}
            iqr = {nz: (np.percentile(np.array(est[nz]), 75, axis=0) - np.percentile(np.array(est[nz]), 25, axis=0))
                   .round(4).tolist() for nz in noises}
            summary.append(f"{name} {solver} λ={lam} {int(ratio * 100)}% K={K}: median {med}  IQR {iqr}")
        fig.tight_layout()
        fig.savefig(out / f"{name}.png", dpi=110)
        plt.close(fig)
    # A vote density like the seed's Fig. 1 (right).
    solver = "f_l1l2_9pt" if "f_l1l2_9pt" in SOLVERS else "f_l1l2_12pt"
    p = off_axis_two_view(1000, inlier_ratio=0.9, lambda1=-0.6, lambda2=-0.05, noise_px=0.5, seed=42)
    res = estimate_two_view(p.x1_px, p.x2_px, SIZE, solver=solver, method="kernel_voting", voting_samples=200)
    fig, ax = plt.subplots(figsize=(5, 4.5))
    g = res.vote_grid
    ax.imshow(res.vote_density.T, origin="lower", extent=(g[0], g[-1], g[0], g[-1]), cmap="viridis")
    ax.plot([p.lambda1_n], [p.lambda2_n], "r+", ms=12, label="truth")
    ax.set_xlabel("λ1")
    ax.set_ylabel("λ2")
    ax.set_title(f"{solver}, σ=0.5 px, 10% mm, K=200: peak ({res.vote_lambda1:.3f}, {res.vote_lambda2:.3f})",
                 fontsize=9)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "vote_density.png", dpi=110)
    plt.close(fig)
    return summary


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=100, help="RANSAC runs per cell (paper: 100)")
    ap.add_argument("--out", type=Path, default=Path("bench_out/ransac"))
    ap.add_argument("--skip-tables", action="store_true")
    ap.add_argument("--skip-voting", action="store_true")
    args = ap.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    args.out.mkdir(parents=True, exist_ok=True)
    log.info("solvers in the table: %s", ", ".join(SOLVERS))
    report = []
    targets = []
    if not args.skip_tables:
        t0 = time.perf_counter()
        cells = ransac_tables(args)
        report.append(format_tables(cells))
        report.append(f"\n(runs per cell: {args.runs}; tables took {time.perf_counter() - t0:.0f} s)")
        for key in ("f_l1l2_9pt", "f_l1l2_9pt+LO"):
            if (key, 0.0, 1000) in cells:
                for m, need in ((0.0, 0.99), (0.2, 0.97)):
                    c = cells[(key, m, 1000)]
                    ratio = np.mean(c["k1"]) / np.mean(c["true"])
                    targets.append((f"{key} 1000 samples, {int(m * 100)}% mm: K1 / true K1 = {ratio:.4f} "
                                    f"(need >= {need})", ratio >= need))
        for ti, table in enumerate((TABLE1, TABLE2)):
            bad = pattern_ok(cells, table)
            targets.append((f"Table {ti + 1} pattern (fewer points -> more K1 in every cell); violations: {bad}",
                            not bad))
    report.append(speed_report(args))
    acc = accuracy_targets(args)
    report.append(f"\n### Default pipeline ({acc['solver']}, adaptive LO-RANSAC + refinement), 15% mismatches, "
                  f"σ = 1 px, λ = (-0.2, -0.3), {args.runs} runs\n{acc}")
    targets.append((f"median |Δλ| after refinement = {acc['median_dlambda']:.5f} (need <= 0.003)",
                    acc["median_dlambda"] <= 0.003))
    targets.append((f"recall (τ = 1 px, of the true model's inliers) = {acc['recall_tau1']:.3f}, "
                    f"precision = {acc['precision_tau1']:.3f} (need >= 0.9, >= 0.97)",
                    acc["recall_tau1"] >= 0.9 and acc["precision_tau1"] >= 0.97))
    targets.append((f"recall (τ = 3 px, of all correct matches) = {acc['recall_tau3']:.3f}, "
                    f"precision = {acc['precision_tau3']:.3f} (need >= 0.9, >= 0.97)",
                    acc["recall_tau3"] >= 0.9 and acc["precision_tau3"] >= 0.97))
    if not args.skip_voting:
        report.append("\n### Kernel voting (Figs. 5-7), PNGs in " + str(args.out))
        report += kernel_voting_figures(args, args.out)
    report.append("\n### Targets")
    report += [f"- {'PASS' if ok else 'FAIL'}: {text}" for text, ok in targets]
    text = "\n".join(report)
    print(text)
    (args.out / "tables.md").write_text(text + "\n")


if __name__ == "__main__":
    main()
