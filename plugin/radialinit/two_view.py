"""Robust two-view estimation with radial distortion (seed paper §6).

:func:`estimate_two_view` takes pixel correspondences (COLMAP's convention:
the centre of the first pixel is (0.5, 0.5)), normalizes them, and runs in
C++ either LO-RANSAC over a solver of the table (``method="ransac"``) or
kernel voting for λ followed by a fixed-λ LO-RANSAC
(``method="kernel_voting"``). Hypotheses are scored by the first-order
distance in distorted pixels to the epipolar curves (MSAC), and the winner is
refined on its inliers (Levenberg–Marquardt on the F / E manifold
with the λ's, Cauchy loss).

Units: ``lambda1``/``lambda2`` are always normalized (``x_n = (x_px - c)/s``);
``F`` acts on normalized points lifted with them, ``E`` on calibrated points
lifted with ``lambda_c = lambda_n (f/s)²``.
"""

from __future__ import annotations

import inspect
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from radialinit import _core
from radialinit._validate import as_point_pair, check_focal, check_point2, check_positive
from radialinit.division import Normalization, lambda_n_to_k, lambda_n_to_px
from radialinit.solvers import SOLVERS

__all__ = [
    "TwoViewResult", "estimate_two_view", "estimate_two_view_many", "focal_from_F", "essential_from_F", "MODELS",
]

# model -> (default solvers, the first one built is used; essential; single_lambda).
# The defaults are the fastest solvers at equal accuracy in scripts/bench_estimators.py
# (README, "Robust estimators: every configuration"): on the seed's protocol (1000
# matches, 20 % mismatches, sigma = tau = 1 px) f_l1l2_12pt takes 0.05x the time of
# f_l1l2_9pt and f_l_9pt 0.4x that of f_l_8pt, for the same median |dlambda|; on the
# rig capture's real pairs their median |dlambda| is within the sampling noise of the
# Groebner solvers' (at 0.05-0.7x their time). Pass solver= for another.
MODELS = {
    "f_l1l2": (("f_l1l2_12pt", "f_l1l2_9pt"), False, False),
    "f_l": (("f_l_9pt", "f_l_8pt"), False, True),
    "e_l": (("e_l_6pt",), True, True),
}
METHODS = ("ransac", "kernel_voting")


@dataclass
class TwoViewResult:
    """Outcome of :func:`estimate_two_view`. ``success=False`` means no model
    with enough inliers was found; the other fields are then not meaningful.

    ``lambda1``/``lambda2`` are in normalized units (``x_n = (x_px - c) / s``,
    ``s = max(w, h) / 2``; :meth:`lambda_px` and :meth:`colmap_k` convert);
    ``inlier_mask`` flags the inlier correspondences. ``repr()`` shows the
    numbers a person reads, not the arrays.
    """

    success: bool
    model: str
    solver: str
    method: str
    lambda1: float
    lambda2: float
    F: np.ndarray | None
    E: np.ndarray | None
    R: np.ndarray | None
    t: np.ndarray | None
    inlier_mask: np.ndarray = field(repr=False)
    num_inliers: int
    num_iterations: int
    runtime_s: float
    normalization1: Normalization
    normalization2: Normalization
    threshold_px: float
    focal1: float | None = None
    focal2: float | None = None
    vote_lambda1: float | None = None
    vote_lambda2: float | None = None
    vote_grid: np.ndarray | None = field(default=None, repr=False)
    vote_density: np.ndarray | None = field(default=None, repr=False)
    vote_roots: np.ndarray | None = field(default=None, repr=False)
    vote_peaks: np.ndarray | None = field(default=None, repr=False)
    num_models: int = 0
    num_local_opt: int = 0

    def __repr__(self) -> str:
        def g(v):
            return "None" if v is None else f"{float(v):.4g}"

        n = int(np.size(self.inlier_mask)) if self.inlier_mask is not None else 0
        parts = [f"success={self.success}", f"model={self.model!r}", f"solver={self.solver!r}",
                 f"method={self.method!r}", f"lambda1={g(self.lambda1)}", f"lambda2={g(self.lambda2)}"]
        parts += [f"{name}={g(getattr(self, name))}" for name in ("focal1", "focal2")
                  if getattr(self, name) is not None]
        parts += [f"num_inliers={self.num_inliers}/{n}", f"num_iterations={self.num_iterations}",
                  f"threshold_px={g(self.threshold_px)}", f"runtime_s={g(self.runtime_s)}"]
        return f"TwoViewResult({', '.join(parts)})"

    def lambda_px(self, image: int = 1) -> float:
        """λ of `image` (1 or 2) in pixel units relative to the principal point."""
        lam, norm = self._side(image)
        return lambda_n_to_px(lam, norm.scale)

    def colmap_k(self, focal: float, image: int = 1) -> float:
        """COLMAP ``SIMPLE_DIVISION``/``DIVISION`` parameter ``k`` of `image` for a focal in pixels."""
        lam, norm = self._side(image)
        return lambda_n_to_k(lam, focal, norm.scale)

    def distances(self, x1_px, x2_px) -> np.ndarray:
        """First-order distance (distorted pixels) of each correspondence to the model."""
        a, b = as_point_pair(x1_px, x2_px, names=("x1_px", "x2_px"))
        if self.F is None:
            raise ValueError("no model: the estimation did not succeed")
        s1, s2 = self.normalization1.scale, self.normalization2.scale
        return _core.epipolar_distances(self.F, self.lambda1, self.lambda2,
                                        self.normalization1.normalize(a), self.normalization2.normalize(b), s1, s2)

    def _side(self, image: int):
        if image == 1:
            return self.lambda1, self.normalization1
        if image == 2:
            return self.lambda2, self.normalization2
        raise ValueError(f"image must be 1 or 2, got {image!r}")


def _check_size(size, name: str) -> tuple[float, float]:
    try:
        w, h = size
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a (width, height) pair, got {size!r}") from None
    return check_positive(w, f"{name}[0] (width)"), check_positive(h, f"{name}[1] (height)")


def _check_int(value, name: str, minimum: int) -> int:
    if (isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer))
            or not minimum <= value < 2**31):
        raise ValueError(f"{name} must be an integer >= {minimum} and < 2**31, got {value!r}")
    return int(value)


def _check_range(r, name: str) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in r)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a (low, high) pair, got {r!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"{name} must be a finite interval with low < high, got {r!r}")
    return lo, hi


def _pick_solver(model: str, solver) -> str:
    if model not in MODELS:
        raise ValueError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    defaults, essential, single = MODELS[model]
    if solver is None:
        for name in defaults:
            if name in SOLVERS:
                return name
        raise ValueError(f"solver: none of the solvers of model {model!r} ({', '.join(defaults)}) is built")
    if solver not in SOLVERS:
        raise ValueError(f"solver must be one of {', '.join(SOLVERS)}, got {solver!r}")
    spec = SOLVERS[solver]
    if spec.essential != essential or spec.single_lambda != single:
        raise ValueError(f"solver {solver!r} does not solve model {model!r}")
    return solver


def _kn(focal: float, norm: Normalization) -> np.ndarray:
    """Normalized-from-calibrated scaling: ``x_n = diag(f/s, f/s, 1) x_c``."""
    return np.diag([focal / norm.scale, focal / norm.scale, 1.0])


def _canonical(M: np.ndarray) -> np.ndarray:
    M = M / np.linalg.norm(M)
    return M if M.flat[np.argmax(np.abs(M))] > 0 else -M


def essential_from_F(F, focal1: float, focal2: float, normalization1: Normalization,
                     normalization2: Normalization) -> np.ndarray:
    """E on calibrated coordinates from F on normalized ones (``E = K2ᵀ F K1``),
    projected on the essential manifold (singular values 1, 1, 0)."""
    F = np.asarray(F, dtype=float)
    if F.shape != (3, 3) or not np.all(np.isfinite(F)):
        raise ValueError("F must be a finite 3x3 array")
    f1 = check_focal(focal1, "focal1")
    f2 = check_focal(focal2, "focal2")
    E = _kn(f2, normalization2).T @ F @ _kn(f1, normalization1)
    E = E / np.abs(E).max() if np.abs(E).max() > 0 else E
    if not np.all(np.isfinite(E)):
        raise ValueError("K2ᵀ F K1 is not finite: focal1/focal2 out of range for these normalizations")
    U, _, Vt = np.linalg.svd(E)
    return _canonical(U @ np.diag([1.0, 1.0, 0.0]) @ Vt)


def _singular_value_gap(F, f, n1, n2) -> float:
    s = np.linalg.svd(_kn(f, n2).T @ F @ _kn(f, n1), compute_uv=False)
    return (s[0] - s[1]) / s[0]


def focal_from_F(F, normalization1: Normalization, normalization2: Normalization | None = None,
                 *, search_range=(0.1, 20.0)) -> float:
    """The focal length (pixels) shared by both cameras, from F on normalized
    coordinates with the principal point at the normalization centre.

    E = K ᵀ F K has two equal singular values for the right focal (Mendonça and
    Cipolla's criterion); the gap ``(σ1 - σ2)/σ1`` is minimised over
    ``f ∈ search_range · s`` (log-spaced grid, then bounded Brent). Ill-posed when
    the optical axes meet (e.g. cameras fixating one point) or the motion is a
    pure translation along the axis: the gap is then flat along f.
    """
    from scipy.optimize import minimize_scalar

    F = np.asarray(F, dtype=float)
    if F.shape != (3, 3) or not np.all(np.isfinite(F)):
        raise ValueError("F must be a finite 3x3 array")
    n1 = normalization1
    n2 = n1 if normalization2 is None else normalization2
    lo, hi = _check_range(search_range, "search_range")
    if lo <= 0:
        raise ValueError(f"search_range must be positive, got {search_range!r}")
    s = n1.scale
    grid = np.geomspace(lo * s, hi * s, 400)
    gaps = np.array([_singular_value_gap(F, f, n1, n2) for f in grid])
    k = int(np.argmin(gaps))
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    res = minimize_scalar(lambda lf: _singular_value_gap(F, np.exp(lf), n1, n2),
                          bounds=(np.log(a), np.log(b)), method="bounded", options={"xatol": 1e-10})
    return float(np.exp(res.x))


def _num_distinct(x1: np.ndarray, x2: np.ndarray, mask) -> int:
    m = np.asarray(mask, dtype=bool)
    return len(np.unique(np.hstack([x1[m], x2[m]]), axis=0))


def estimate_two_view(
    x1_px,
    x2_px,
    image_size1,
    image_size2=None,
    *,
    model: str = "f_l1l2",
    solver: str | None = None,
    focal1: float | None = None,
    focal2: float | None = None,
    principal_point1=None,
    principal_point2=None,
    threshold_px: float = 1.0,
    method: str = "ransac",
    max_iterations: int = 10000,
    min_iterations: int = 100,
    success_probability: float = 0.9999,
    lambda_range=(-1.0, 1.0),
    scoring: str = "msac",
    adaptive: bool = True,
    local_optimization: bool = True,
    refine: bool = True,
    voting_samples: int = 100,
    voting_bandwidth: float = 0.02,
    voting_grid_step: float = 0.0025,
    voting_peaks: int = 3,
    min_inliers: int | None = None,
    seed: int = 0,
) -> TwoViewResult:
    """Robust F + λ1 + λ2 (``f_l1l2``), F + λ (``f_l``) or E + λ (``e_l``) from
    pixel correspondences ``x1_px[i] ↔ x2_px[i]``.

    ``image_size*`` is ``(width, height)``; the principal points default to the
    image centres. ``e_l`` needs ``focal1`` (``focal2`` defaults to it); with a
    focal, the ``f_*`` models also return E and the pose. ``lambda_range`` is the
    feasible interval of normalized λ. ``scoring="ransac"`` counts inliers
    instead of MSAC. Kernel voting draws ``voting_samples`` minimal samples and
    votes their feasible roots with a Gaussian kernel of width
    ``voting_bandwidth`` on a grid of step ``voting_grid_step``; λ is fixed at
    each of the ``voting_peaks`` highest peaks in turn for an 8-point LO-RANSAC,
    the best-scoring one is refined (``vote_lambda*`` is the highest peak). The same seed
    gives the same result. ``success`` needs ``min_inliers`` distinct inlier
    correspondences (default twice the solver's sample size, at least 15).
    """
    p = _prepare(**locals())
    return _build_result(p, _core.estimate_two_view(*p.core_args))


_SIGNATURE = inspect.signature(estimate_two_view)


def estimate_two_view_many(problems, *, num_threads: int = -1, **shared_kwargs) -> list[TwoViewResult]:
    """:func:`estimate_two_view` on many independent image pairs, run by
    `num_threads` C++ threads (``-1``: all cores) with the GIL released.

    Each problem is a dict of the arguments of :func:`estimate_two_view`
    (``x1_px``, ``x2_px``, ``image_size1`` and optionally ``image_size2``,
    ``model``, ``solver``, ``focal1``, ``principal_point1``, ``seed``,
    ``lambda_range``, ``threshold_px``, ...); `shared_kwargs` are defaults for
    every problem, which a problem's own entries override. Returns the results
    in input order, each equal to the single call with the same arguments (same
    seed, same result, whatever `num_threads`). A bad problem raises ValueError
    naming its index (``problems[i]: ...``) before anything runs.
    """
    unknown = sorted(set(shared_kwargs) - set(_SIGNATURE.parameters))
    if unknown:
        raise TypeError(f"estimate_two_view_many() got unexpected keyword argument(s) {', '.join(unknown)}")
    if (isinstance(num_threads, bool) or not isinstance(num_threads, (numbers.Integral, np.integer))
            or not (num_threads == -1 or 1 <= num_threads < 2**31)):
        raise ValueError(f"num_threads must be -1 (all cores) or a positive integer, got {num_threads!r}")
    if isinstance(problems, (Mapping, str, bytes)):
        raise ValueError("problems must be a sequence of dicts (one per image pair), got a single "
                         f"{type(problems).__name__}")
    prepared = []
    for i, problem in enumerate(problems):
        if not isinstance(problem, Mapping):
            raise ValueError(f"problems[{i}] must be a dict of estimate_two_view arguments, "
                             f"got {type(problem).__name__}")
        try:
            bound = _SIGNATURE.bind(**{**shared_kwargs, **problem})
        except TypeError as e:
            raise ValueError(f"problems[{i}]: {e}") from None
        bound.apply_defaults()
        try:
            prepared.append(_prepare(**bound.arguments))
        except ValueError as e:
            raise ValueError(f"problems[{i}]: {e}") from None
    if not prepared:
        return []
    results = _core.estimate_two_view_many([p.core_args for p in prepared], int(num_threads))
    return [_build_result(p, r) for p, r in zip(prepared, results)]


@dataclass
class _Prepared:
    """The checked arguments of one estimation: what the core call needs
    (`core_args`, the argument tuple of ``_core.estimate_two_view``) and what
    the result is built from."""

    model: str
    solver: str
    essential: bool
    method: str
    x1: np.ndarray
    x2: np.ndarray
    u1: np.ndarray
    u2: np.ndarray
    n1: Normalization
    n2: Normalization
    focal1: float | None
    focal2: float | None
    threshold_px: float
    min_inliers: int
    to_n: tuple[float, float]
    core_args: tuple


def _prepare(x1_px, x2_px, image_size1, image_size2, *, model, solver, focal1, focal2, principal_point1,
             principal_point2, threshold_px, method, max_iterations, min_iterations, success_probability,
             lambda_range, scoring, adaptive, local_optimization, refine, voting_samples, voting_bandwidth,
             voting_grid_step, voting_peaks, min_inliers, seed) -> _Prepared:
    """Checks the arguments of :func:`estimate_two_view` (ValueError naming the
    argument) and normalizes the points."""
    solver = _pick_solver(model, solver)
    spec = SOLVERS[solver]
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if scoring not in ("msac", "ransac"):
        raise ValueError(f"scoring must be 'msac' or 'ransac', got {scoring!r}")
    x1, x2 = as_point_pair(x1_px, x2_px, min_count=max(spec.num_points, 8), names=("x1_px", "x2_px"))
    w1, h1 = _check_size(image_size1, "image_size1")
    w2, h2 = _check_size(image_size1 if image_size2 is None else image_size2, "image_size2")
    if focal1 is not None:
        focal1 = check_focal(focal1, "focal1")
    if focal2 is not None:
        focal2 = check_focal(focal2, "focal2")
    elif focal1 is not None:
        focal2 = focal1
    if spec.essential and focal1 is None:
        raise ValueError(f"focal1 is required for model {model!r}")
    if focal1 is None and focal2 is not None:
        raise ValueError("focal2 given without focal1")
    threshold_px = check_positive(threshold_px, "threshold_px")
    max_iterations = _check_int(max_iterations, "max_iterations", 1)
    min_iterations = _check_int(min_iterations, "min_iterations", 0)
    success_probability = float(success_probability)
    if not 0.0 < success_probability < 1.0:
        raise ValueError(f"success_probability must be in (0, 1), got {success_probability!r}")
    lambda_range = _check_range(lambda_range, "lambda_range")
    voting_samples = _check_int(voting_samples, "voting_samples", 1)
    voting_peaks = _check_int(voting_peaks, "voting_peaks", 1)
    voting_bandwidth = check_positive(voting_bandwidth, "voting_bandwidth")
    voting_grid_step = check_positive(voting_grid_step, "voting_grid_step")
    if (lambda_range[1] - lambda_range[0]) / voting_grid_step > 4000:
        raise ValueError("voting_grid_step is too fine for lambda_range (more than 4000 cells per axis)")
    seed = _check_int(seed, "seed", 0)
    min_inliers = max(2 * spec.num_points, 15) if min_inliers is None else _check_int(min_inliers, "min_inliers", 0)
    pp1 = None if principal_point1 is None else check_point2(principal_point1, "principal_point1")
    pp2 = None if principal_point2 is None else check_point2(principal_point2, "principal_point2")
    n1 = Normalization.from_image_size(w1, h1, pp1)
    n2 = Normalization.from_image_size(w2, h2, pp2)

    if spec.essential:
        scales = (focal1, focal2)
        to_n = ((n1.scale / focal1) ** 2, (n2.scale / focal2) ** 2)
    else:
        scales = (n1.scale, n2.scale)
        to_n = (1.0, 1.0)
    u1 = (x1 - np.asarray(n1.center)) / scales[0]
    u2 = (x2 - np.asarray(n2.center)) / scales[1]
    core_args = (
        u1, u2, solver, method, threshold_px, scales[0], scales[1], lambda_range, to_n,
        max_iterations, min_iterations, success_probability, bool(adaptive), bool(local_optimization),
        bool(refine), scoring == "msac", seed, voting_samples, voting_bandwidth, voting_grid_step, voting_peaks,
        10, 50, min_inliers,
    )
    return _Prepared(model=model, solver=solver, essential=spec.essential, method=method, x1=x1, x2=x2, u1=u1,
                     u2=u2, n1=n1, n2=n2, focal1=focal1, focal2=focal2, threshold_px=threshold_px,
                     min_inliers=min_inliers, to_n=to_n, core_args=core_args)


def _build_result(p: _Prepared, r: dict) -> TwoViewResult:
    """The TwoViewResult of one estimation from its checked arguments and the
    dict of the core call."""
    x1, x2, u1, u2, n1, n2 = p.x1, p.x2, p.u1, p.u2, p.n1, p.n2
    focal1, focal2, to_n, min_inliers = p.focal1, p.focal2, p.to_n, p.min_inliers
    lam1, lam2 = r["lambda1"] * to_n[0], r["lambda2"] * to_n[1]
    # Repeated correspondences all fit any model: only distinct ones count as support.
    success = bool(r["success"]) and _num_distinct(x1, x2, r["inlier_mask"]) >= min_inliers
    F = E = R = t = None
    if success and p.essential:
        E = r["M"]
        F = _canonical(np.linalg.inv(_kn(focal2, n2)).T @ E @ np.linalg.inv(_kn(focal1, n1)))
        R, t = r["R"], r["t"]
    elif success:
        F = r["M"]
        if focal1 is not None:
            E = essential_from_F(F, focal1, focal2, n1, n2)
            k1, k2 = lam1 * (focal1 / n1.scale) ** 2, lam2 * (focal2 / n2.scale) ** 2
            m = r["inlier_mask"]
            R, t, _ = _core.relative_pose_from_essential(E, u1[m] * n1.scale / focal1, u2[m] * n2.scale / focal2,
                                                         k1, k2)
    res = TwoViewResult(
        success=success, model=p.model, solver=p.solver, method=p.method, lambda1=float(lam1), lambda2=float(lam2),
        F=F, E=E, R=R, t=t, inlier_mask=np.asarray(r["inlier_mask"], dtype=bool).copy()
        if success else np.zeros(len(x1), bool),
        num_inliers=int(r["num_inliers"]) if success else 0, num_iterations=int(r["num_iterations"]),
        runtime_s=float(r["runtime_s"]), normalization1=n1, normalization2=n2, threshold_px=p.threshold_px,
        focal1=focal1, focal2=focal2, num_models=int(r["num_models"]), num_local_opt=int(r["num_local_opt"]),
    )
    if p.method == "kernel_voting":
        res.vote_lambda1, res.vote_lambda2 = float(r["vote_lambda1_n"]), float(r["vote_lambda2_n"])
        density = np.asarray(r["vote_density"])
        res.vote_density = density[:, 0] if density.shape[1] == 1 else density
        res.vote_grid = r["vote_grid_lo"] + r["vote_grid_step"] * np.arange(density.shape[0])
        res.vote_roots = np.asarray(r["vote_roots"])
        res.vote_peaks = np.asarray(r["vote_peaks"])
    return res
