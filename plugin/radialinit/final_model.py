"""The final camera model: our division camera upgraded, after mapping, to the
model a user asks for (``OPENCV_FISHEYE``, ``DIVISION``, …) or the one the
reconstruction's held-out observations prefer (``auto``).

Per camera, in this order:

1. **Ray fit.** The target model is fitted to the division camera's viewing
   rays over its image disc (the detected image circle, else the whole image),
   by least squares on the rays (unit-vector differences, ≈ angles), the
   principal point kept. The division rays come from the closed form
   (:func:`radialinit.division.lift`), valid beyond 90°; the target's from
   pycolmap's ``cam_ray_from_img``. COLMAP's fisheye models neither project
   nor unproject rays beyond 90° (``img_from_cam`` gives NaN); for the
   Kannala–Brandt family (``OPENCV_FISHEYE``, ``FISHEYE``, ``SIMPLE_FISHEYE``)
   the fit reaches beyond 90° through an exact identity of the model: the
   camera with focal ``a f`` and coefficients ``k_i a^(2i)`` maps ``θ / a``
   where the original maps ``θ`` (:func:`kb_rays`). The other models are
   fitted up to ``MAX_COLMAP_THETA_DEG``.
2. **Bundle adjustment with the new model** (COLMAP's, as
   :mod:`radialinit.mapping` runs it), staged: the focal lengths first, the
   distortion then, the principal point last and only where the data
   determines it: freed, it must move at least
   ``mapping.MIN_PRINCIPAL_POINT_SIGMAS`` standard deviations (the upgraded
   model's bundle-adjustment covariance) and lower the camera's held-out error
   by ``PRINCIPAL_POINT_MARGIN``. This holds for a principal point from the
   image circle too: the circle's centre need not be the optical axis (the
   real 200° lens: 1.45 px apart), and the division camera could not tell,
   because a free principal point absorbs its misfit, which the upgraded
   model no longer has.
3. **Evidence.** A seeded ``HELD_OUT_FRACTION`` of the 3-D points, with their
   tracks, is left out of every candidate's adjustment; afterwards each is
   re-adjusted with the fitted cameras and poses held and its observations'
   reprojection errors measured (truncated at ``MAX_ERROR_PX``), per camera.
   ``auto`` takes, of ``AUTO_CANDIDATES``, the one with the fewest parameters
   whose held-out error is within ``AUTO_MARGIN`` of the lowest.
4. **Guard.** A camera keeps its division camera when the target does not
   lower its held-out error, or drifts from it (focal beyond
   ``mapping.MAX_FOCAL_CHANGE``, principal point beyond ``mapping.MAX_PRINCIPAL_POINT_CHANGE``
   of the image size, non-finite parameters); the reason is logged and kept.
5. **Final.** The chosen cameras on the whole model: the staged adjustment,
   then COLMAP's iterative global refinement (re-triangulation, track
   completion and merging, filtering), so that every point uses them.
6. **The remaining images.** Images that mapping with the division camera
   did not register are tried again with the upgraded cameras (held), by
   COLMAP's incremental mapper, and the refinement of 5 is repeated when any
   registers.
7. **Robust end.** Where every camera is upgraded (or the division
   refinement was robust already): the refinement with a Cauchy loss, then
   the points beyond ``MAX_POINT_ERROR_SIGMAS`` at that optimum deleted and a
   last robust adjustment. The division refinement gates its robust pass
   because a Cauchy loss down-weights the rim, where a division camera
   misfits a real lens; an upgraded camera fits it, and what the loss then
   down-weights are wrong tracks (a moving hand, T-junctions).
"""

from __future__ import annotations

import copy
import logging
from collections import Counter

import numpy as np
import pycolmap
from scipy.optimize import least_squares

from radialinit import division
from radialinit.mapping import (MIN_PRINCIPAL_POINT_SIGMAS, camera_drift, iterative_refinement,
                                principal_point_shifts_in_sigmas, refine_globally, residual_scale,
                                without_coherent_outliers)

log = logging.getLogger(__name__)

__all__ = ["TARGET_MODELS", "FINAL_MODELS", "AUTO_CANDIDATES", "check_final_model", "disc_pixels", "kb_rays",
           "model_rays", "fit_model", "held_out_points", "evaluate_model", "upgrade_model", "upgrade_models"]

TARGET_MODELS = ("SIMPLE_DIVISION", "DIVISION", "SIMPLE_FISHEYE", "FISHEYE", "OPENCV_FISHEYE",
                 "RAD_TAN_THIN_PRISM_FISHEYE")
FINAL_MODELS = TARGET_MODELS + ("auto",)
AUTO_CANDIDATES = ("SIMPLE_FISHEYE", "SIMPLE_DIVISION", "DIVISION", "OPENCV_FISHEYE")  # fewest parameters first
KANNALA_BRANDT = ("SIMPLE_FISHEYE", "FISHEYE", "OPENCV_FISHEYE")
HELD_OUT_FRACTION = 0.15
AUTO_MARGIN = 0.03  # a model with fewer parameters is kept within this (relative) of the lowest held-out error
# Freeing a principal point must also lower its camera's held-out error by this (relative). Measured
# (shift in sigmas on the trial, held-out gain): the real 200° set 10.9, 1.5 % (its circle's centre
# 1.45 px from the calibration's, freed 0.5 px); the real 180° set 3.0, 1.0 % (ray error 0.15° ->
# 0.08°: a thin margin); held: the rendered courtyard 0.4; the rig's cameras 0.8-7.7 sigmas with
# held-out changes of -1.3 ... +0.24 % (their circles give them within 0.1 px).
PRINCIPAL_POINT_MARGIN = 0.005
MAX_ERROR_PX = 4.0  # held-out errors are truncated here (COLMAP's filtering bound)
# The robust end deletes points beyond this many residual sigmas at a robust optimum (a Gaussian
# observation exceeds it with probability 3e-4). Measured, whole runs with `auto` (points deleted;
# README "The final camera model"): the rig 8.3-8.6 % (the moving hand; seed 1's cam3 0.091° ->
# 0.026° of ray error), the courtyard 6.9 % (rotation 0.046° -> 0.027°), the real sets 7.0 % and 4.1 %.
MAX_POINT_ERROR_SIGMAS = 4.0
MAX_COLMAP_THETA_DEG = 89.5  # COLMAP's fisheye models stop at 90°
MAX_FIT_THETA_DEG = 175.0  # the Kannala–Brandt identity's reach with KB_SCALE = 2
KB_SCALE = 2.0


def check_final_model(name) -> str:
    """``name`` if it is one of ``FINAL_MODELS``; ValueError listing them otherwise."""
    if name not in FINAL_MODELS:
        raise ValueError(f"final_model must be one of {', '.join(FINAL_MODELS)}, got {name!r}")
    return name


# ------------------------------------------------------------------ rays


def disc_pixels(camera, circle: dict | None = None, step_px: float = 4.0) -> np.ndarray:
    """Pixel grid inside the image and inside ``circle`` (``center``,
    ``radius``: the detected image circle), or the whole image without one."""
    xs, ys = np.meshgrid(np.arange(step_px / 2, camera.width, step_px), np.arange(step_px / 2, camera.height, step_px))
    px = np.column_stack([xs.ravel(), ys.ravel()])
    if circle is None:
        return px
    cx, cy = circle["center"]
    return px[np.hypot(px[:, 0] - cx, px[:, 1] - cy) <= circle["radius"]]


def division_rays(camera, pixels) -> np.ndarray:
    """Unit rays of a ``SIMPLE_DIVISION`` or ``DIVISION`` camera in closed form,
    valid beyond 90°."""
    p = camera.params
    f = (p[0], p[0]) if camera.model.name == "SIMPLE_DIVISION" else (p[0], p[1])
    rays = division.lift((np.asarray(pixels, dtype=float) - [p[-3], p[-2]]) / f, p[-1])
    return rays / np.linalg.norm(rays, axis=1, keepdims=True)


def _kb_scaled(camera, a: float):
    """The Kannala–Brandt camera that maps ``θ / a`` where ``camera`` maps ``θ``:
    ``r = f θ_d(θ)`` with ``θ_d(θ) = θ (1 + Σ k_i θ^(2i))`` equals
    ``(a f) θ'_d(θ / a)`` with ``k'_i = k_i a^(2i)``."""
    scaled = copy.copy(camera)
    p = np.array(camera.params, dtype=float)
    p[list(camera.focal_length_idxs())] *= a
    extra = list(camera.extra_params_idxs())
    p[extra] *= a ** (2.0 * np.arange(1, len(extra) + 1))
    scaled.params = p
    return scaled


def kb_rays(camera, pixels) -> np.ndarray:
    """Unit rays of a Kannala–Brandt camera, beyond 90° too: pycolmap
    unprojects through :func:`_kb_scaled` (angles halved), the angle is then
    doubled about the same azimuth."""
    half = np.asarray(_kb_scaled(camera, KB_SCALE).cam_ray_from_img(np.asarray(pixels, dtype=float)), dtype=float)
    theta = KB_SCALE * np.arccos(np.clip(half[:, 2], -1.0, 1.0))
    azimuth = np.arctan2(half[:, 1], half[:, 0])
    return np.column_stack([np.sin(theta) * np.cos(azimuth), np.sin(theta) * np.sin(azimuth), np.cos(theta)])


def model_rays(camera, pixels) -> np.ndarray:
    """Unit viewing rays of pixels of any camera: closed form for the division
    models, the identity of :func:`kb_rays` for Kannala–Brandt (both valid
    beyond 90°, where COLMAP's own unprojection folds the rays back), pycolmap
    otherwise; NaN where the camera has no ray."""
    if camera.model.name in ("SIMPLE_DIVISION", "DIVISION"):
        return division_rays(camera, pixels)
    if camera.model.name in KANNALA_BRANDT:
        return kb_rays(camera, pixels)
    rays = np.asarray(camera.cam_ray_from_img(np.asarray(pixels, dtype=float)), dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return rays / np.linalg.norm(rays, axis=1, keepdims=True)


def _angles_deg(a, b) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        ang = np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b)))
    return np.where(np.isfinite(ang), ang, 180.0)


def _initial_camera(source, model: str):
    """``model`` with ``source``'s focal and principal point and no distortion."""
    f, cx, cy = source.params[0], source.principal_point_x, source.principal_point_y
    cam = pycolmap.Camera.create_from_model_name(source.camera_id, model, f, source.width, source.height)
    p = np.zeros(len(cam.params))
    p[list(cam.focal_length_idxs())] = f
    p[list(cam.principal_point_idxs())] = cx, cy
    cam.params = p
    cam.has_prior_focal_length = source.has_prior_focal_length
    return cam


def fit_model(source, model: str, pixels) -> tuple[pycolmap.Camera, dict]:
    """``model`` fitted to the rays of the ``SIMPLE_DIVISION`` camera
    ``source`` at ``pixels`` (least squares on unit-ray differences; the
    principal point kept). Pixels whose division ray is beyond what the target
    can represent (``MAX_COLMAP_THETA_DEG``, or ``MAX_FIT_THETA_DEG`` for
    Kannala–Brandt and ``SIMPLE_DIVISION`` itself) are left out. Returns the
    camera and its fit: ``ray_error_deg_mean``, ``ray_error_deg_max``,
    ``max_theta_deg`` (the largest ray angle fitted), ``num_pixels``."""
    check_final_model(model)
    target = division_rays(source, pixels)
    theta = np.degrees(np.arccos(np.clip(target[:, 2], -1.0, 1.0)))
    reach = MAX_FIT_THETA_DEG if model in KANNALA_BRANDT + ("SIMPLE_DIVISION",) else MAX_COLMAP_THETA_DEG
    keep = theta <= reach
    px, target = np.asarray(pixels, dtype=float)[keep], target[keep]
    cam = _initial_camera(source, model)
    if model == "SIMPLE_DIVISION":
        cam.params = source.params
    free = [*cam.focal_length_idxs(), *cam.extra_params_idxs()]
    if model == "DIVISION":
        cam.params = [*cam.params[:4], source.params[3]]
    elif model != "SIMPLE_DIVISION":
        p0 = np.array(cam.params, dtype=float)

        def residuals(x):
            p = p0.copy()
            p[free] = x
            cam.params = p
            r = (model_rays(cam, px) - target).ravel()
            return np.where(np.isfinite(r), r, 2.0)

        sol = least_squares(residuals, p0[free], x_scale="jac", method="trf")
        p = p0.copy()
        p[free] = sol.x
        cam.params = p
    err = _angles_deg(model_rays(cam, px), target)
    return cam, {"ray_error_deg_mean": float(err.mean()), "ray_error_deg_max": float(err.max()),
                 "max_theta_deg": float(theta[keep].max()), "num_pixels": int(len(px))}


# ------------------------------------------------------------- evidence


def held_out_points(rec, fraction: float = HELD_OUT_FRACTION, seed: int = 0) -> dict:
    """A seeded random ``fraction`` of ``rec``'s 3-D points: id → ``(xyz, [(image_id, point2D_idx), …])``."""
    ids = np.array(sorted(rec.point3D_ids()), dtype=np.int64)
    rng = np.random.default_rng(seed)
    chosen = rng.choice(ids, size=int(round(fraction * len(ids))), replace=False) if len(ids) else ids
    return {int(pid): (np.array(rec.point3D(pid).xyz), [(int(e.image_id), int(e.point2D_idx))
                                                         for e in rec.point3D(pid).track.elements])
            for pid in sorted(chosen)}


def _observation_errors(rec, point_ids=None) -> list:
    """``(camera_id, image_id, point2D_idx, error_px)`` of every observation
    (of ``point_ids`` only, if given); ``inf`` where the camera cannot project
    the point (COLMAP's fisheye models beyond 90°)."""
    wanted = None if point_ids is None else set(point_ids)
    out = []
    for image_id in rec.reg_image_ids():
        image = rec.image(image_id)
        obs = [(i, p.point3D_id, p.xy) for i, p in enumerate(image.points2D)
               if p.has_point3D() and (wanted is None or p.point3D_id in wanted)]
        if not obs:
            continue
        xyz = np.array([rec.point3D(pid).xyz for _, pid, _ in obs])
        with np.errstate(invalid="ignore"):
            proj = np.asarray(image.camera.img_from_cam(image.cam_from_world() * xyz), dtype=float)
            err = np.linalg.norm(proj - np.array([xy for _, _, xy in obs]), axis=1)
        err = np.where(np.isfinite(err), err, np.inf)
        out += [(image.camera_id, image_id, i, float(e)) for (i, _, _), e in zip(obs, err)]
    return out


def _drop_unprojectable(rec, point_ids=None) -> list:
    """Delete the observations (of ``point_ids``) that ``rec``'s cameras cannot
    project; returns their camera ids, one per observation."""
    bad = [(cid, iid, idx) for cid, iid, idx, e in _observation_errors(rec, point_ids) if not np.isfinite(e)]
    for _, iid, idx in bad:
        if rec.image(iid).point2D(idx).has_point3D():
            rec.delete_observation(iid, idx)
    return [cid for cid, _, _ in bad]


def _adjust(rec, models: dict, circles: dict, free_pp=(), num_threads: int = -1) -> tuple[dict, int]:
    """``rec``'s cameras replaced by their ray fits to ``models`` (camera id →
    model), the observations they cannot project deleted, then bundle-adjusted
    in stages: focal, + distortion, + principal point of the cameras
    ``free_pp`` (the others held). Returns the fits and the deleted observations per camera."""
    fits = {}
    for cid, cam in list(rec.cameras.items()):
        rec.cameras[cid], fits[cid] = fit_model(cam, models[cid], disc_pixels(cam, circles.get(cid)))
    dropped = Counter(_drop_unprojectable(rec))
    refine_globally(rec, False, num_threads, refine_extra_params=False)
    refine_globally(rec, False, num_threads)
    if free_pp:
        refine_globally(rec, True, num_threads, constant_cameras=[c for c in rec.cameras if c not in free_pp])
    return fits, dropped


def _held_out_errors(rec, held: dict) -> dict:
    """``held`` put back into ``rec`` and adjusted alone (cameras and poses
    held); camera id → the reprojection errors of their observations (px,
    truncated at ``MAX_ERROR_PX``, which an observation the camera cannot
    project counts)."""
    new_ids = []
    for xyz, elements in held.values():
        track = pycolmap.Track()
        for image_id, idx in elements:
            track.add_element(image_id, idx)
        new_ids.append(rec.add_point3D(xyz, track))
    errors: dict = {}
    for cid in _drop_unprojectable(rec, new_ids):
        errors.setdefault(cid, []).append(MAX_ERROR_PX)
    new_ids = [pid for pid in new_ids if rec.exists_point3D(pid)]
    ba = pycolmap.BundleAdjustmentOptions(refine_focal_length=False, refine_principal_point=False,
                                          refine_extra_params=False, refine_rig_from_world=False,
                                          refine_sensor_from_rig=False, print_summary=False)
    config = pycolmap.BundleAdjustmentConfig()
    for pid in new_ids:
        config.add_variable_point(pid)
    if new_ids:
        pycolmap.create_default_bundle_adjuster(ba, config, rec).solve()
    for cid, _, _, err in _observation_errors(rec, new_ids):
        errors.setdefault(cid, []).append(min(err, MAX_ERROR_PX))
    return errors


def evaluate_model(rec, held: dict, models: dict, circles: dict, free_pp=(), num_threads: int = -1) -> dict:
    """The held-out evidence for ``models`` (camera id → model): on a copy of
    ``rec`` without the ``held`` points, :func:`_adjust`, then
    :func:`_held_out_errors`. Per camera: ``held_out_error_px`` (mean),
    ``num_held_out_observations``, ``num_params``, ``params`` (named),
    ``ray_fit`` (the fit to the division camera), ``drift`` (:func:`radialinit.mapping.camera_drift`,
    or None) and ``num_observations_dropped`` (those it cannot project)."""
    return _trial(rec, held, models, circles, free_pp, num_threads)[1]


def _trial(rec, held: dict, models: dict, circles: dict, free_pp=(), num_threads: int = -1):
    """:func:`evaluate_model`'s adjusted copy of ``rec`` and its evidence."""
    trial = copy.deepcopy(rec)
    for pid in held:
        trial.delete_point3D(pid)
    fits, dropped = _adjust(trial, models, circles, free_pp, num_threads)
    errors = _held_out_errors(trial, held)
    out = {}
    for cid, cam in trial.cameras.items():
        e = errors.get(cid, [])
        out[cid] = {"model": models[cid], "held_out_error_px": float(np.mean(e)) if e else None,
                    "num_held_out_observations": len(e), "num_params": len(cam.params),
                    "params": dict(zip([n.strip() for n in cam.params_info.split(",")], map(float, cam.params))),
                    "ray_fit": fits[cid], "drift": camera_drift(rec.camera(cid), cam, check_lambda=False),
                    "num_observations_dropped": dropped.get(cid, 0)}
    return trial, out


# --------------------------------------------------------------- choice


def _better(new: dict, old: dict, margin: float) -> bool:
    return (new["drift"] is None and new["held_out_error_px"] is not None and old["held_out_error_px"] is not None
            and new["held_out_error_px"] < (1.0 - margin) * old["held_out_error_px"])


def _choose(evidence: dict, final_model: str) -> tuple[str, str]:
    """One camera's model and why, from its ``evidence`` (model → entry of :func:`evaluate_model`)."""
    base = evidence["SIMPLE_DIVISION"]
    if final_model != "auto":
        new = evidence[final_model]
        if final_model == "SIMPLE_DIVISION" or _better(new, base, 0.0):
            return final_model, "requested"
        why = f"drifted ({new['drift']})" if new["drift"] else (
            f"held-out error {_px(new)} not below the division camera's {_px(base)}")
        return "SIMPLE_DIVISION", f"{final_model} refused: {why}"
    usable = [m for m in AUTO_CANDIDATES
              if evidence[m]["drift"] is None and evidence[m]["held_out_error_px"] is not None]
    if "SIMPLE_DIVISION" not in usable:
        return "SIMPLE_DIVISION", "no held-out evidence for the division camera itself"
    best = min(evidence[m]["held_out_error_px"] for m in usable)
    chosen = next(m for m in usable if evidence[m]["held_out_error_px"] <= (1.0 + AUTO_MARGIN) * best)
    return chosen, (f"the fewest parameters within {100 * AUTO_MARGIN:.0f} % of the lowest held-out error: "
                    + ", ".join(f"{m} {_px(evidence[m])}" + (f" (drifted: {evidence[m]['drift']})"
                                                              if evidence[m]["drift"] else "")
                                for m in AUTO_CANDIDATES))


def _px(entry: dict) -> str:
    e = entry["held_out_error_px"]
    return "unmeasured" if e is None else f"{e:.4f} px"


def upgrade_model(rec, cache, options, final_model: str, circles: dict | None = None,
                  refine_principal_point: bool | None = None, seed: int = 0, robust: bool | None = None):
    """The final cameras of one reconstruction (module docstring).

    Parameters
    ----------
    rec : pycolmap.Reconstruction
        Mapped and refined with ``SIMPLE_DIVISION`` cameras; not changed.
    cache : pycolmap.DatabaseCache
        The mapping's (for the re-triangulation).
    options : pycolmap.IncrementalPipelineOptions
        The mapping's options with the intrinsics freed.
    final_model : str
        One of ``FINAL_MODELS``.
    circles : dict, optional
        Camera id → image circle (``center``, ``radius``) where one was detected.
    refine_principal_point : bool or None
        None: each upgraded camera's principal point is freed where the data
        determines it (:func:`_choose_principal_points`); True: also freed,
        unconditionally, where no image circle gave it; False: all held.
    seed : int
        Seed of the held-out choice.
    robust : bool or None
        End with :func:`_robust_end`: True (the division refinement was
        robust, :func:`radialinit.mapping.has_coherent_outliers`, or the user
        asked), False (never), None (where every camera is upgraded).

    Returns
    -------
    (pycolmap.Reconstruction, dict)
        The upgraded model (a new one) and its evidence for ``summary.json``.
    """
    check_final_model(final_model)
    circles = circles or {}
    bad = {cid: c.model.name for cid, c in rec.cameras.items() if c.model.name != "SIMPLE_DIVISION"}
    if bad:
        raise ValueError(f"final model: expects SIMPLE_DIVISION cameras to upgrade, got {bad}")
    held = held_out_points(rec, HELD_OUT_FRACTION, seed)
    names = AUTO_CANDIDATES if final_model == "auto" else tuple(dict.fromkeys(("SIMPLE_DIVISION", final_model)))
    threads = options.num_threads
    trials = {m: _trial(rec, held, {cid: m for cid in rec.cameras}, circles, (), threads) for m in names}
    runs = {m: evidence for m, (_, evidence) in trials.items()}
    cameras = {}
    for cid in rec.cameras:
        model, reason = _choose({m: runs[m][cid] for m in names}, final_model)
        cameras[cid] = {"model": model, "reason": reason, "principal_point_refined": False,
                        "candidates": {m: runs[m][cid] for m in names}}
    if refine_principal_point is not False:
        chosen = {c["model"] for c in cameras.values()}
        # One model for every camera: its candidate run is the principal points' held trial.
        held_trial = trials[chosen.pop()] if len(chosen) == 1 else None
        _choose_principal_points(rec, held, cameras, circles, bool(refine_principal_point), threads, held_trial)
    del trials
    final, added, deleted = _final(rec, cache, options, cameras, circles, robust)
    info = {"requested": final_model, "held_out_fraction": HELD_OUT_FRACTION, "seed": seed,
            "num_images_registered_after_the_upgrade": added, "robust_end": deleted is not None,
            "num_points_deleted_at_the_robust_end": deleted or 0,
            "num_held_out_points": len(held), "num_held_out_observations": sum(len(t) for _, t in held.values()),
            "cameras": {str(cid): c for cid, c in cameras.items()}}
    for cid, c in sorted(cameras.items()):
        refused = final_model not in ("auto", c["model"])
        (log.warning if refused else log.info)("camera %d: final model %s (%s)", cid, c["model"], c["reason"])
    return final, info


def _choose_principal_points(rec, held: dict, cameras: dict, circles: dict, forced: bool, num_threads: int,
                             held_trial=None) -> None:
    """Sets ``principal_point_refined`` of each upgraded camera of ``cameras``:
    with every upgraded principal point freed (:func:`_trial`), a camera's is
    kept free if it moved at least ``MIN_PRINCIPAL_POINT_SIGMAS`` and lowered
    its held-out error by ``PRINCIPAL_POINT_MARGIN`` (or if ``forced`` and no
    image circle gave it); ``principal_point_evidence`` says why.
    ``held_trial``: the :func:`_trial` of the chosen models with every
    principal point held, if it was run already."""
    models = {cid: c["model"] for cid, c in cameras.items()}
    candidates = [cid for cid, m in models.items() if m != "SIMPLE_DIVISION"]
    if not candidates:
        return
    held_trial, held_evidence = held_trial or _trial(rec, held, models, circles, (), num_threads)
    free_trial, free_evidence = _trial(rec, held, models, circles, candidates, num_threads)
    sigmas = principal_point_shifts_in_sigmas(held_trial, free_trial, candidates, num_threads)
    for cid in candidates:
        determined = (sigmas[cid] >= MIN_PRINCIPAL_POINT_SIGMAS
                      and _better(free_evidence[cid], held_evidence[cid], PRINCIPAL_POINT_MARGIN))
        cameras[cid]["principal_point_refined"] = determined or (forced and cid not in circles)
        cameras[cid]["principal_point_evidence"] = {
            **free_evidence[cid], "shift_sigmas": sigmas[cid],
            "held_out_error_px_held": held_evidence[cid]["held_out_error_px"]}
        log.info("camera %d: principal point %s (freed: %.2f sigmas, held-out error %s -> %s)", cid,
                 "freed" if cameras[cid]["principal_point_refined"] else "held", sigmas[cid],
                 _px(held_evidence[cid]), _px(free_evidence[cid]))


def _final(rec, cache, options, cameras: dict, circles: dict, robust: bool | None = None):
    """The chosen models on the whole of ``rec``: :func:`_adjust`, COLMAP's
    iterative refinement, :func:`_register_remaining` (and the refinement
    again if any registers), then :func:`_robust_end` if ``robust``, or if
    it is None and every camera is upgraded. A camera that drifts keeps its division camera
    (``cameras`` updated with why) and the final is redone. Returns the model,
    how many images registered after the upgrade, and the robust end's
    deleted points (None without it)."""
    while True:  # ends: a camera kept as SIMPLE_DIVISION never drifts here
        final = copy.deepcopy(rec)
        models = {cid: c["model"] for cid, c in cameras.items()}
        _, dropped = _adjust(final, models, circles,
                             [cid for cid, c in cameras.items() if c["principal_point_refined"]], options.num_threads)
        for cid, c in cameras.items():
            c["num_observations_dropped"] = dropped.get(cid, 0)
        # COLMAP loads the model against the cache's cameras: a copy of the cache with the new ones.
        final_cache = pycolmap.DatabaseCache.create_from_cache(
            cache, pycolmap.DatabaseCacheOptions(min_num_matches=options.min_num_matches))
        for cid, cam in final.cameras.items():
            final_cache.cameras[cid] = cam
        iterative_refinement(final, final_cache, options)
        if (added := _register_remaining(final, final_cache, options)):
            iterative_refinement(final, final_cache, options)
        deleted = None
        if robust or (robust is None and all(m != "SIMPLE_DIVISION" for m in models.values())):
            final, deleted = _robust_end(final, final_cache, options)
        final.update_point_3d_errors()
        drifted = {cid: why for cid, cam in final.cameras.items() if models[cid] != "SIMPLE_DIVISION"
                   and (why := camera_drift(rec.camera(cid), cam, check_lambda=False))}
        if not drifted:
            return final, added, deleted
        for cid, why in drifted.items():
            log.warning("camera %d: %s drifted in the final adjustment (%s); keeping the division camera",
                        cid, models[cid], why)
            cameras[cid].update(model="SIMPLE_DIVISION", principal_point_refined=False,
                                reason=f"{models[cid]} drifted in the final adjustment ({why})")


def _robust_end(rec, cache, options):
    """The iterative refinement again with a Cauchy loss at the residuals'
    scale, the points whose error at that optimum exceeds ``MAX_POINT_ERROR_SIGMAS``
    of the scale deleted, and a last robust adjustment (no re-triangulation,
    which would bring their tracks back). Returns the model and the number
    of points deleted."""
    iterative_refinement(rec, cache, options, cauchy_scale_px=residual_scale(rec))
    scale = residual_scale(rec)
    out, deleted = without_coherent_outliers(rec, MAX_POINT_ERROR_SIGMAS * scale, options.num_threads)
    if deleted:
        refine_globally(out, num_threads=options.num_threads, cauchy_scale_px=residual_scale(out))
    log.info("final model: %d of %d points beyond %.2f px (%.0f sigmas) at a robust optimum deleted", deleted,
             rec.num_points3D(), MAX_POINT_ERROR_SIGMAS * scale, MAX_POINT_ERROR_SIGMAS)
    return out, deleted


def _register_remaining(rec, cache, options) -> int:
    """The images of ``cache`` that ``rec`` lacks, registered into it where
    they can be by COLMAP's incremental mapper (the next best image first,
    each triangulated and locally adjusted with the cameras held); returns
    how many were."""
    mapper = pycolmap.IncrementalMapper(cache)
    mapper.begin_reconstruction(rec)
    mapper_options, triangulation = options.get_mapper(), options.get_triangulation()
    local_ba = options.get_local_bundle_adjustment()
    local_ba.refine_focal_length = local_ba.refine_principal_point = local_ba.refine_extra_params = False
    added, tried = 0, set()
    while (candidates := [i for i in mapper.find_next_images(mapper_options, False) if i not in tried]):
        image_id = candidates[0]
        tried.add(image_id)
        if mapper.register_next_image(mapper_options, image_id):
            mapper.triangulate_image(triangulation, image_id)
            mapper.iterative_local_refinement(options.ba_local_max_refinements, options.ba_local_max_refinement_change,
                                              mapper_options, local_ba, triangulation, image_id)
            added += 1
            tried.clear()  # a newly registered image may make a tried one registrable
    mapper.end_reconstruction(False)
    if added:
        log.info("%d image(s) that the division camera left out registered with the upgraded camera(s)", added)
    return added


def upgrade_models(models: list, cache, options, final_model: str, calibration: dict, seed: int = 0,
                   robust=None, refine_principal_point: bool | None = None):
    """:func:`upgrade_model` for every reconstruction of ``models``, with the
    image circles of ``calibration`` (camera id →
    :class:`radialinit.calibrate.CameraCalibration`), ``robust`` per model
    (as :func:`upgrade_model`'s; default None) and ``refine_principal_point``. Returns the new models
    and the evidence per model (largest first)."""
    circles = {cid: cal.image_circle for cid, cal in calibration.items() if cal.image_circle}
    robust = robust or [None] * len(models)
    out = [upgrade_model(rec, cache, options, final_model, circles, refine_principal_point, seed, r)
           for rec, r in zip(models, robust)]
    return [rec for rec, _ in out], [info for _, info in out]
