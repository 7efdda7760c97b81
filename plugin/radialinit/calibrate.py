"""Per-camera intrinsics (principal point, λ, focal) from the evidence of many
image pairs.

On real video two views often do not determine λ at all: nearly forward motion
moves points along radial lines, where distortion acts, and a wrong λ then fits
as well as the right one. So no pair decides a camera. Every pair says how well
it determines each quantity, and only the pairs that do determine it vote:

1. **Principal point**: the centre of the image circle where one is visible
   (:mod:`radialinit.image_circle`), else the image centre.
2. **λ** (normalized units: ``x_n = (x_px - c) / s``, ``s = max(w, h) / 2``):
   each pair's robust two-view estimate (LO-RANSAC, F + shared λ or
   F + λ1 + λ2; all pairs at once in C++ threads), then its *profile*: for λ
   on a grid, F re-fitted with λ fixed (robust LM from the neighbouring grid
   point) and the MSAC cost of all putative matches, in units of τ² ("inliers
   lost"). A pair is informative on λ when the best λ far from its minimum costs
   at least ``min_lambda_margin`` inliers more (no second mode, no flat valley),
   and at least ``min_lambda_margin_fraction`` of its inliers: a real lens is no
   division lens, and on a short baseline that misfit alone, growing with the
   number of matches, can make a wrong λ (even of the wrong sign) win by a few
   inliers out of a thousand (measured on the rendered rig: 0.6–1.3 % for the
   wrong-sign minima of frames 1–3 apart, 2–8 % for the right ones).
   The camera's λ minimises the sum of its informative pairs' profiles, each
   clipped at ``profile_clip``: a vote in which no single pair can outweigh
   many. A cross-camera pair (rigs, one camera per image) votes for both of its
   cameras, each profiled with the other's λ held at its pooled value.
3. **Focal**: with λ fixed at the pooled value, each pair's F gives the focal
   for which E = Kᵀ F K has two equal singular values (Mendonça–Cipolla). A
   pair constrains f when that gap is small at its minimum and rises at ×/÷ 1.3
   by at least ``min_focal_rise`` and twice its minimum (a pure translation
   leaves it flat); the camera's focal is the weighted median (in log f, by the
   rise) over those pairs.
"""

from __future__ import annotations

import logging
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field, replace

import numpy as np
import pycolmap

from radialinit import _core, division
from radialinit.database import open_database
from radialinit.image_circle import detect_image_circle
from radialinit.two_view import estimate_two_view_many, focal_from_F

log = logging.getLogger(__name__)

__all__ = ["CalibrationOptions", "PairEvidence", "CameraCalibration", "calibrate_cameras", "lambda_profile",
           "pool_lambda", "pool_focal", "focal_evidence"]


@dataclass
class CalibrationOptions:
    """How pairs are chosen, estimated and weighed."""

    threshold_px: float = 2.0  # τ: tolerates the division model's misfit at a real lens's rim
    lambda_min: float = -3.5  # normalized λ of 200° lenses is about −1.8; a small circle needs less
    lambda_max: float = 1.0
    lambda_step: float = 0.1
    min_matches: int = 30
    max_pairs_per_camera: int = 300
    lambda_separation: float = 0.4  # a second mode this far from the minimum ...
    min_lambda_margin: float = 5.0  # ... must cost this many inliers more, or the pair does not vote,
    min_lambda_margin_fraction: float = 0.02  # and this fraction of the pair's inliers (see below)
    profile_clip: float = 10.0
    min_lambda_pairs: int = 2
    ambiguity_margin: float = 3.0  # a second mode within this many inliers per voting pair is tried too
    max_focal_gap: float = 0.1
    min_focal_rise: float = 0.01
    min_focal_pairs: int = 2
    num_threads: int = -1
    seed: int = 0

    @property
    def grid(self) -> np.ndarray:
        n = int(round((self.lambda_max - self.lambda_min) / self.lambda_step))
        return self.lambda_min + self.lambda_step * np.arange(n + 1)


@dataclass
class Vote:
    """What one pair says about one of its cameras: how well it determines
    that camera's λ (its profile, with the other camera's λ tied or held) and
    its focal."""

    camera_id: int
    lambda_margin: float | None = None  # inliers lost by the best far-away λ
    lambda_informative: bool = False
    profile: list | None = field(default=None, repr=False)
    focal: float | None = None
    focal_gap: float | None = None
    focal_rise: float | None = None
    focal_informative: bool = False


@dataclass
class PairEvidence:
    """What one pair says about its cameras (λ in normalized units): its own
    estimate, and a vote per camera (one for a same-camera pair)."""

    image_id1: int
    image_id2: int
    image1: str
    image2: str
    camera_id1: int
    camera_id2: int
    num_matches: int
    num_inliers: int = 0
    lambda1_n: float | None = None  # the pair's own estimate
    lambda2_n: float | None = None
    votes: list = field(default_factory=list)

    def vote(self, camera_id: int) -> Vote | None:
        return next((v for v in self.votes if v.camera_id == camera_id), None)

    def to_dict(self) -> dict:
        d = asdict(self)
        for v in d["votes"]:
            v.pop("profile")
        return d


@dataclass
class CameraCalibration:
    """One camera's pooled intrinsics and the evidence behind them."""

    camera_id: int
    width: int
    height: int
    principal_point: tuple[float, float]
    principal_point_source: str
    image_circle: dict | None = None
    lambda_n: float | None = None
    lambda_n_spread: float | None = None  # median |λ_pair − λ| of the voting pairs
    lambda_margin: float | None = None  # per voting pair, of the pooled profile's second mode
    lambda_second_n: float | None = None  # that second mode
    num_lambda_pairs: int = 0
    focal: float | None = None
    focal_spread: float | None = None  # median |log f_pair − log f| of the voting pairs
    num_focal_pairs: int = 0
    trusted: bool = False
    reason: str = ""
    # The camera at the second mode, when the pairs leave λ ambiguous: more than two views decide.
    alternative: "CameraCalibration | None" = field(default=None, repr=False)

    @property
    def normalization(self) -> division.Normalization:
        return division.Normalization.from_image_size(self.width, self.height, self.principal_point)

    @property
    def k(self) -> float:
        """COLMAP's ``SIMPLE_DIVISION`` parameter."""
        return division.lambda_n_to_k(self.lambda_n, self.focal, self.normalization.scale)

    def camera(self) -> pycolmap.Camera:
        """The ``SIMPLE_DIVISION`` camera, flagged with a focal prior."""
        cam = pycolmap.Camera(model="SIMPLE_DIVISION", width=self.width, height=self.height,
                              params=[self.focal, *self.principal_point, self.k])
        cam.camera_id = self.camera_id
        cam.has_prior_focal_length = True
        return cam

    def to_dict(self) -> dict:
        d = asdict(self)
        d["alternative"] = None if self.alternative is None else {
            "lambda_n": self.alternative.lambda_n, "focal": self.alternative.focal,
            "num_focal_pairs": self.alternative.num_focal_pairs}
        d["principal_point"] = [float(v) for v in self.principal_point]
        if self.trusted:
            d["colmap_camera"] = {"model": "SIMPLE_DIVISION", "f": self.focal, "cx": self.principal_point[0],
                                  "cy": self.principal_point[1], "k": self.k}
        return d


# ------------------------------------------------------------- profiles


def lambda_profile(F, lambda_start: float, x1_n, x2_n, scale1: float, scale2: float, grid, threshold_px: float,
                   other_lambda: float | None = None) -> np.ndarray:
    """Inliers lost, ``Σ min(d², τ²)/τ² − min``, over ``grid`` of λ (of camera 1;
    camera 2 shares it, or is held at ``other_lambda``), F re-fitted at each λ
    by robust LM, continued outward from the grid point nearest ``lambda_start``."""
    grid = np.asarray(grid, dtype=float)
    cost = np.full(len(grid), np.nan)
    k0 = int(np.argmin(np.abs(grid - lambda_start)))
    for indices in (range(k0, len(grid)), range(k0, -1, -1)):
        M = F
        for k in indices:
            l2 = grid[k] if other_lambda is None else other_lambda
            M, _, _, _ = _core.refine_epipolar(M, grid[k], l2, x1_n, x2_n, scale1, scale2, False, "fixed",
                                               threshold_px, 20)
            d = _core.epipolar_distances(M, grid[k], l2, x1_n, x2_n, scale1, scale2)
            cost[k] = np.sum(np.minimum(np.nan_to_num(d, nan=np.inf) ** 2, threshold_px**2)) / threshold_px**2
    return cost - np.nanmin(cost)


def lambda_margin(profile, grid, separation: float) -> float:
    """Inliers lost by the best λ at least ``separation`` from the profile's minimum."""
    profile, grid = np.asarray(profile), np.asarray(grid)
    far = np.abs(grid - grid[int(np.nanargmin(profile))]) >= separation - 1e-9  # grid rounding
    return float(np.nanmin(profile[far])) if far.any() else 0.0


def _parabolic_min(values, grid) -> float:
    k = int(np.nanargmin(values))
    if 0 < k < len(grid) - 1:
        a, b, c = values[k - 1], values[k], values[k + 1]
        den = a - 2 * b + c
        if den > 0:
            return float(grid[k] + 0.5 * (a - c) / den * (grid[1] - grid[0]))
    return float(grid[k])


def summed_profile(profiles, clip: float) -> np.ndarray:
    """The sum of profiles each clipped at ``clip`` (NaN counts as ``clip``), minimum 0."""
    total = np.sum([np.minimum(np.nan_to_num(p, nan=clip), clip) for p in profiles], axis=0)
    return total - total.min()


def pool_lambda(profiles, grid, clip: float, separation: float) -> tuple[float, float, float]:
    """``(λ, margin, second)``: the minimum of :func:`summed_profile`; the
    extra cost, per pair, of the best λ at least ``separation`` away; that λ."""
    total = summed_profile(profiles, clip)
    lam = _parabolic_min(total, grid)
    far = np.abs(grid - grid[int(np.argmin(total))]) >= separation - 1e-9
    second = float(grid[far][int(np.argmin(total[far]))]) if far.any() else lam
    return lam, lambda_margin(total, grid, separation) / len(profiles), second


# ---------------------------------------------------------------- focal


def _gap(F, f1: float, f2: float, n1, n2) -> float:
    k1, k2 = np.diag([f1 / n1.scale, f1 / n1.scale, 1.0]), np.diag([f2 / n2.scale, f2 / n2.scale, 1.0])
    s = np.linalg.svd(k2.T @ F @ k1, compute_uv=False)
    return float((s[0] - s[1]) / s[0])


def focal_evidence(F, n1, n2, other_focal: float | None = None) -> tuple[float, float, float]:
    """``(f, gap, rise)`` of camera 1 from F (camera 2 shares f, or has
    ``other_focal``): the focal minimising the singular-value gap of E, the gap
    there, and how much it rises at ×/÷ 1.3 (0 when f is not determined)."""
    if other_focal is None:
        f = focal_from_F(F, n1, n2)
        gap = lambda v: _gap(F, v, v, n1, n2)  # noqa: E731
    else:
        fs = np.geomspace(0.1 * n1.scale, 20.0 * n1.scale, 400)
        f = float(fs[int(np.argmin([_gap(F, v, other_focal, n1, n2) for v in fs]))])
        gap = lambda v: _gap(F, v, other_focal, n1, n2)  # noqa: E731
    g0 = gap(f)
    at_bound = not 0.12 * n1.scale < f < 18.0 * n1.scale
    rise = 0.0 if at_bound else min(gap(f * 1.3), gap(f / 1.3)) - g0
    return float(f), float(g0), float(rise)


def pool_focal(focals, weights) -> tuple[float, float]:
    """``(f, spread)``: weighted median of log f, and the median |log f_i − log f|."""
    lf, w = np.log(np.asarray(focals, float)), np.asarray(weights, float)
    order = np.argsort(lf)
    c = np.cumsum(w[order])
    med = lf[order][int(np.searchsorted(c, 0.5 * c[-1]))]
    return float(np.exp(med)), float(np.median(np.abs(lf - med)))


# ---------------------------------------------------------------- pairs


@dataclass
class _Pair:
    evidence: PairEvidence
    x1: np.ndarray
    x2: np.ndarray
    F: np.ndarray | None = None


def _read_pairs(database, opts: CalibrationOptions) -> tuple[list[_Pair], dict, dict]:
    """Every pair with enough putative matches, at most ``max_pairs_per_camera``
    per camera pair (most matches first); images and cameras by id."""
    with open_database(database) as db:
        images = {im.image_id: im for im in db.read_all_images()}
        cameras = {c.camera_id: c for c in db.read_all_cameras()}
        pair_ids, counts = db.read_num_matches()
        keypoints = {}
        ranked = sorted(zip(pair_ids, counts), key=lambda t: (-t[1], t[0]))
        per_group: dict = {}
        pairs = []
        for pair_id, n in ranked:
            if n < opts.min_matches:
                break
            id1, id2 = pycolmap.pair_id_to_image_pair(pair_id)
            group = tuple(sorted((images[id1].camera_id, images[id2].camera_id)))
            if per_group.get(group, 0) >= opts.max_pairs_per_camera:
                continue
            per_group[group] = per_group.get(group, 0) + 1
            for i in (id1, id2):
                if i not in keypoints:
                    keypoints[i] = db.read_keypoints(i)[:, :2].astype(np.float64)
            m = np.asarray(db.read_matches(id1, id2), dtype=np.int64).reshape(-1, 2)
            ev = PairEvidence(int(id1), int(id2), images[id1].name, images[id2].name,
                              int(images[id1].camera_id), int(images[id2].camera_id), len(m))
            pairs.append(_Pair(ev, keypoints[id1][m[:, 0]], keypoints[id2][m[:, 1]]))
    return pairs, images, cameras


def _threads(n: int) -> int:
    return (os.cpu_count() or 1) if n == -1 else n


def _map(fn, items, num_threads: int) -> list:
    """``fn`` over ``items`` in threads (the C++ calls release the GIL)."""
    if _threads(num_threads) == 1:
        return [fn(x) for x in items]
    with ThreadPoolExecutor(_threads(num_threads)) as pool:
        return list(pool.map(fn, items))


def _normalizations(pair: _Pair, calib: dict):
    c1, c2 = calib[pair.evidence.camera_id1], calib[pair.evidence.camera_id2]
    return c1.normalization, c2.normalization


def _estimate_all(pairs: list[_Pair], calib: dict, opts: CalibrationOptions) -> None:
    """Each pair's robust estimate with its λ free (shared within one camera),
    in C++ threads; pair ``i`` is seeded with ``seed + i``."""
    problems = []
    for i, pair in enumerate(pairs):
        ev = pair.evidence
        c1, c2 = calib[ev.camera_id1], calib[ev.camera_id2]
        same = ev.camera_id1 == ev.camera_id2
        problems.append({"x1_px": pair.x1, "x2_px": pair.x2, "image_size1": (c1.width, c1.height),
                         "image_size2": (c2.width, c2.height), "model": "f_l" if same else "f_l1l2",
                         "solver": "f_l_9pt" if same else "f_l1l2_12pt", "principal_point1": c1.principal_point,
                         "principal_point2": c2.principal_point, "seed": opts.seed + i})
    results = estimate_two_view_many(problems, num_threads=opts.num_threads, threshold_px=opts.threshold_px,
                                     method="ransac", lambda_range=(opts.lambda_min, opts.lambda_max))
    for pair, res in zip(pairs, results):
        if res.success:
            pair.evidence.num_inliers = res.num_inliers
            pair.evidence.lambda1_n, pair.evidence.lambda2_n = res.lambda1, res.lambda2
            pair.F = res.F


def _oriented(pair: _Pair, calib: dict, camera_id: int):
    """The pair's normalized points, normalizations and F with ``camera_id`` as image 1."""
    ev = pair.evidence
    n1, n2 = calib[ev.camera_id1].normalization, calib[ev.camera_id2].normalization
    x1, x2, F, other = n1.normalize(pair.x1), n2.normalize(pair.x2), pair.F, ev.camera_id2
    if ev.camera_id1 != camera_id:
        return x2, x1, n2, n1, F.T, ev.camera_id1, ev.lambda2_n, ev.lambda1_n
    return x1, x2, n1, n2, F, other, ev.lambda1_n, ev.lambda2_n


def _profile(pair: _Pair, calib: dict, opts: CalibrationOptions, camera_id: int) -> None:
    """A λ vote for ``camera_id``: its profile, tied to the other image's λ in
    a same-camera pair, else with the other camera's λ held at its pooled value
    (or, before it has one, at this pair's own estimate)."""
    x1, x2, n1, n2, F, other, own, own_other = _oriented(pair, calib, camera_id)
    same = other == camera_id
    held = None if same else (calib[other].lambda_n if calib[other].lambda_n is not None else own_other)
    prof = lambda_profile(F, own, x1, x2, n1.scale, n2.scale, opts.grid, opts.threshold_px, held)
    vote = Vote(camera_id, profile=prof.tolist(), lambda_margin=lambda_margin(prof, opts.grid, opts.lambda_separation))
    vote.lambda_informative = vote.lambda_margin >= max(opts.min_lambda_margin,
                                                        opts.min_lambda_margin_fraction * pair.evidence.num_inliers)
    pair.evidence.votes = [v for v in pair.evidence.votes if v.camera_id != camera_id] + [vote]


def _focal_evidence(pair: _Pair, calib: dict, opts: CalibrationOptions, camera_id: int) -> tuple:
    """``(f, gap, rise, informative)`` for ``camera_id`` with the λ's of
    ``calib`` fixed; the other camera's focal is shared (same camera), held at
    its pooled value, or, before it has one, assumed equal."""
    x1, x2, n1, n2, F, other, _, _ = _oriented(pair, calib, camera_id)
    F, _, _, _ = _core.refine_epipolar(F, calib[camera_id].lambda_n, calib[other].lambda_n, x1, x2, n1.scale,
                                       n2.scale, False, "fixed", opts.threshold_px, 30)
    f, gap, rise = focal_evidence(F, n1, n2, None if other == camera_id else calib[other].focal)
    return f, gap, rise, gap <= opts.max_focal_gap and rise >= max(opts.min_focal_rise, 2.0 * gap)


def _focal(pair: _Pair, calib: dict, opts: CalibrationOptions, camera_id: int) -> None:
    vote = pair.evidence.vote(camera_id)
    vote.focal, vote.focal_gap, vote.focal_rise, vote.focal_informative = _focal_evidence(pair, calib, opts, camera_id)


def _alternative(cal: CameraCalibration, calib: dict, pairs, opts: CalibrationOptions) -> CameraCalibration | None:
    """The camera at its pooled profile's second mode, focal re-voted there by
    its same-camera pairs; None if they do not determine one."""
    alt = replace(cal, lambda_n=cal.lambda_second_n, alternative=None)
    trial = {**calib, cal.camera_id: alt}
    mine = [p for p in pairs if p.evidence.camera_id1 == p.evidence.camera_id2 == cal.camera_id]
    votes = [e for e in (_focal_evidence(p, trial, opts, cal.camera_id) for p in mine) if e[3]]
    alt.num_focal_pairs = len(votes)
    if len(votes) < opts.min_focal_pairs:
        return None
    alt.focal, alt.focal_spread = pool_focal([v[0] for v in votes], [v[2] for v in votes])
    return alt


# -------------------------------------------------------------- cameras


def _principal_points(image_dir, images: dict, cameras: dict, seed: int) -> dict:
    calib = {}
    for cam_id, cam in cameras.items():
        paths = [f"{image_dir}/{im.name}" for im in images.values() if im.camera_id == cam_id]
        circle = detect_image_circle(sorted(paths), (cam.width, cam.height), seed) if image_dir else None
        pp = circle.center if circle else (cam.width / 2.0, cam.height / 2.0)
        calib[cam_id] = CameraCalibration(int(cam_id), int(cam.width), int(cam.height), pp,
                                          "image circle" if circle else "image centre",
                                          circle.to_dict() if circle else None)
    return calib


def _votes(pairs, camera_id: int) -> list[Vote]:
    return [v for p in pairs for v in p.evidence.votes if v.camera_id == camera_id]


def _pool_camera_lambda(cal: CameraCalibration, pairs, opts: CalibrationOptions) -> None:
    voters = [v for v in _votes(pairs, cal.camera_id) if v.lambda_informative]
    cal.num_lambda_pairs = len(voters)
    if len(voters) < opts.min_lambda_pairs:
        return
    cal.lambda_n, cal.lambda_margin, cal.lambda_second_n = pool_lambda(
        [v.profile for v in voters], opts.grid, opts.profile_clip, opts.lambda_separation)
    mins = [opts.grid[int(np.nanargmin(v.profile))] for v in voters]
    cal.lambda_n_spread = float(np.median(np.abs(np.asarray(mins) - cal.lambda_n)))


def _pool_camera_focal(cal: CameraCalibration, pairs, opts: CalibrationOptions) -> None:
    voters = [v for v in _votes(pairs, cal.camera_id) if v.focal_informative]
    cal.num_focal_pairs = len(voters)
    if len(voters) >= opts.min_focal_pairs:
        cal.focal, cal.focal_spread = pool_focal([v.focal for v in voters], [v.focal_rise for v in voters])


def _verdict(cal: CameraCalibration, opts: CalibrationOptions) -> None:
    if cal.lambda_n is None:
        cal.reason = f"lambda: {cal.num_lambda_pairs} informative pairs (need {opts.min_lambda_pairs})"
    elif cal.focal is None:
        cal.reason = f"focal: {cal.num_focal_pairs} pairs constrain it (need {opts.min_focal_pairs})"
    else:
        cal.trusted, cal.reason = True, ""


def calibrate_cameras(database, image_dir=None, options: CalibrationOptions | None = None,
                      show_progress: bool = False) -> tuple[dict, list[PairEvidence], dict]:
    """Calibrate every camera of a COLMAP database from its pairs' putative matches.

    Parameters
    ----------
    database : path
        A COLMAP database with features and matches; it is only read.
    image_dir : path, optional
        The images, where each camera's image circle is looked for (without
        it the principal points are the image centres).
    options : CalibrationOptions, optional
    show_progress : bool

    Returns
    -------
    calibrations : dict[int, CameraCalibration]
        By camera id; ``trusted`` says whether the evidence sufficed.
    evidence : list[PairEvidence]
        Every pair's estimate and votes, images named by file name.
    stats : dict
        ``num_pairs``, ``num_estimated``, ``runtime_s``, ``pairs_per_s``.
    """
    from tqdm import tqdm

    opts = options or CalibrationOptions()
    t0 = time.perf_counter()
    pairs, images, cameras = _read_pairs(database, opts)
    calib = _principal_points(image_dir, images, cameras, opts.seed)
    log.info("estimating %d pairs ...", len(pairs))
    _estimate_all(pairs, calib, opts)
    ok = [p for p in pairs if p.F is not None]
    same = [p for p in ok if p.evidence.camera_id1 == p.evidence.camera_id2]
    cross = [p for p in ok if p.evidence.camera_id1 != p.evidence.camera_id2]
    bar = tqdm(total=4 * len(ok), desc="profiling pairs", unit="step", disable=not show_progress, leave=False)

    def each_side(fn, pairs, known_only=False):
        """``fn(pair, camera)`` for both cameras of every pair (once for a same-camera
        pair), a pair per task so that no two threads write one pair's votes."""
        def run(p):
            ev = p.evidence
            if not known_only or (calib[ev.camera_id1].lambda_n is not None
                                  and calib[ev.camera_id2].lambda_n is not None):
                for c in dict.fromkeys((ev.camera_id1, ev.camera_id2)):
                    fn(p, c)
            bar.update(2)
        _map(run, pairs, opts.num_threads)

    # λ: same-camera pairs first; then cross-camera pairs, each side with the other camera held.
    each_side(lambda p, c: _profile(p, calib, opts, c), same)
    for cal in calib.values():
        _pool_camera_lambda(cal, same, opts)
    each_side(lambda p, c: _profile(p, calib, opts, c), cross)
    for cal in calib.values():
        _pool_camera_lambda(cal, ok, opts)
    # Focal, with every λ fixed at its pooled value, in the same order.
    each_side(lambda p, c: _focal(p, calib, opts, c), same, known_only=True)
    for cal in calib.values():
        _pool_camera_focal(cal, same, opts)
    each_side(lambda p, c: _focal(p, calib, opts, c), cross, known_only=True)
    for cal in calib.values():
        _pool_camera_focal(cal, ok, opts)
        _verdict(cal, opts)
    for cal in calib.values():
        if cal.trusted and cal.lambda_margin < opts.ambiguity_margin:
            cal.alternative = _alternative(cal, calib, same, opts)
    bar.close()
    elapsed = time.perf_counter() - t0
    stats = {"num_pairs": len(pairs), "num_estimated": len(ok), "runtime_s": elapsed,
             "pairs_per_s": len(pairs) / elapsed if elapsed > 0 else None}
    log.info("calibrated from %d pairs in %.1f s (%.0f pairs/s)", len(pairs), elapsed, stats["pairs_per_s"] or 0)
    for cal in calib.values():
        log.info("camera %d: %s", cal.camera_id, _describe(cal))
    return calib, [p.evidence for p in pairs], stats


def _describe(cal: CameraCalibration) -> str:
    lam = "-" if cal.lambda_n is None else f"{cal.lambda_n:.3f}"
    f = "-" if cal.focal is None else f"{cal.focal:.1f} px"
    pp = f"({cal.principal_point[0]:.1f}, {cal.principal_point[1]:.1f}) from the {cal.principal_point_source}"
    tail = "" if cal.trusted else f"; not trusted: {cal.reason}"
    return (f"lambda_n {lam} ({cal.num_lambda_pairs} pairs), f {f} ({cal.num_focal_pairs} pairs), "
            f"principal point {pp}{tail}")
