"""Mapping: COLMAP's incremental pipeline, from our seeded reconstruction or
from COLMAP's own start, with progress, and the staged refinement of the
intrinsics.

Staging (why): a calibrated camera given to COLMAP with its usual free
intrinsics can diverge while the model is small (one real rig: f 251 → 8865).
So our cameras stay fixed while images are registered; COLMAP's iterative
global refinement then frees f and k on the whole model (and the principal
point of a camera whose image circle did not give it), and a guard keeps the
calibrated camera of any camera that this moves beyond what its evidence allows.
"""

from __future__ import annotations

import copy
import logging

import numpy as np
import pycolmap
from tqdm import tqdm

from radialinit.database import open_database

log = logging.getLogger(__name__)

__all__ = ["pipeline_options", "continue_mapping", "colmap_mapping", "refine_globally", "refine_with_guard",
           "refine_choosing_principal_points", "iterative_refinement", "without_coherent_outliers", "camera_drift",
           "residual_scale", "has_coherent_outliers", "MIN_COHERENT_OUTLIER_FRACTION",
           "MAX_FOCAL_CHANGE", "MAX_LAMBDA_CHANGE",
           "MAX_PRINCIPAL_POINT_CHANGE", "MIN_PRINCIPAL_POINT_SIGMAS", "MIN_PRINCIPAL_POINT_GAIN",
           "principal_point_shifts_in_sigmas"]

MAX_FOCAL_CHANGE = 0.25  # relative
MAX_LAMBDA_CHANGE = 0.5  # normalized units
MAX_PRINCIPAL_POINT_CHANGE = 0.05  # of max(width, height)
# A freed principal point is kept only where it moved further than its uncertainty allows
# (MIN_PRINCIPAL_POINT_SIGMAS, Mahalanobis distance under the bundle adjustment's covariance)
# and the mean reprojection error drops by MIN_PRINCIPAL_POINT_GAIN. Measured (shift in sigmas,
# gain): the real 180 deg set, principal point 8 px off the centre: 37, 0.66 % once the points
# beyond the bound at a robust optimum are gone (2.0 % with them; ray error 1.41 -> 0.45 deg).
# Held, rightly: the rendered courtyard (true point at the centre) 1.9, 0.08 % (freed it absorbs
# the division model's misfit, 0.08 -> 0.20 deg); three courtyard images 1.9, 3.4 % (freed it
# wanders 9 px off, 2.1 deg); room_division 0. The gain bound guards large models, where a
# misfit-absorbing shift can pass the sigma test.
MIN_PRINCIPAL_POINT_SIGMAS = 3.0
MIN_PRINCIPAL_POINT_GAIN = 0.005
# Points beyond the filter bound at a robust optimum, as a fraction of all: 4 px is 8-10 residual
# sigmas, which Gaussian noise never reaches. Measured: the rendered rig 1.8-4.6 % (a moving hand),
# the real sets 0.1 % (boofcv, 1 of 1 007) and 0.6 % (babelcalib, 13 of 2 132), the other rendered scenes 0.
MIN_COHERENT_OUTLIER_FRACTION = 0.01


def pipeline_options(num_threads: int, seed: int, image_dir, cameras=(), refine_intrinsics: bool = True,
                     refine_principal_point: bool = False) -> pycolmap.IncrementalPipelineOptions:
    """COLMAP's incremental options with our threads and seed, intrinsics
    refined or held, and a bogus-camera threshold (``max_extra_param``) wide
    enough for the strongest ``k``."""
    po = pycolmap.IncrementalPipelineOptions()
    po.num_threads = num_threads
    po.random_seed = seed
    po.image_path = str(image_dir)
    po.ba_refine_focal_length = refine_intrinsics
    po.ba_refine_extra_params = refine_intrinsics
    po.ba_refine_principal_point = refine_intrinsics and refine_principal_point
    ks = [abs(c.params[-1]) for c in cameras]
    po.max_extra_param = max([1.0] + [2.0 * k for k in ks])
    return po


def continue_mapping(cache, manager, options: pycolmap.IncrementalPipelineOptions, show_progress: bool = False):
    """Let ``IncrementalPipeline`` register the remaining images into the
    seeded reconstruction (and build further models from what is left)."""
    pipeline = pycolmap.IncrementalPipeline(options, cache, manager)
    _run_with_progress(pipeline, manager, cache.num_images(), show_progress)
    return _sorted_models(manager)


def database_cache(database, options: pycolmap.IncrementalPipelineOptions):
    """The database's correspondence graph, as COLMAP's mapping reads it (pairs with
    at least ``options.min_num_matches`` verified matches)."""
    with open_database(database) as db:
        return pycolmap.DatabaseCache.create(db, pycolmap.DatabaseCacheOptions(min_num_matches=options.min_num_matches))


def colmap_mapping(database, options: pycolmap.IncrementalPipelineOptions, show_progress: bool = False):
    """COLMAP's own incremental mapping: its initial pair, pose and camera."""
    cache = database_cache(database, options)
    manager = pycolmap.ReconstructionManager()
    pipeline = pycolmap.IncrementalPipeline(options, cache, manager)
    _run_with_progress(pipeline, manager, cache.num_images(), show_progress)
    return _sorted_models(manager)


def registered_image_names(manager) -> set:
    """The distinct images registered in any model of ``manager``."""
    names = set()
    for i in range(manager.size()):
        rec = manager.get(i)
        names.update(rec.image(image_id).name for image_id in rec.reg_image_ids())
    return names


def _run_with_progress(pipeline, manager, num_images: int, show_progress: bool) -> None:
    """Run ``pipeline``; the bar counts the distinct images registered so far
    in any of ``manager``'s models (a later model may retry an image)."""
    bar = tqdm(total=num_images, desc="registering images", unit="img", disable=not show_progress, leave=False)

    def advance() -> None:
        if not bar.disable:
            bar.update(min(len(registered_image_names(manager)), bar.total) - bar.n)

    advance()
    pipeline.add_callback(pycolmap.IncrementalPipelineCallback.INITIAL_IMAGE_PAIR_REG_CALLBACK, advance)
    pipeline.add_callback(pycolmap.IncrementalPipelineCallback.NEXT_IMAGE_REG_CALLBACK, advance)
    try:
        pipeline.run()
        advance()
    finally:
        bar.close()


def _sorted_models(manager) -> list:
    models = [manager.get(i) for i in range(manager.size())]
    models = [m for m in models if m.num_reg_images() > 0]
    return sorted(models, key=lambda m: (-m.num_reg_images(), -m.num_points3D()))


def refine_globally(reconstruction, refine_principal_point: bool = False, num_threads: int = -1,
                    constant_cameras=(), refine_extra_params: bool = True,
                    cauchy_scale_px: float | None = None) -> pycolmap.CeresBundleAdjuster:
    """Global bundle adjustment of poses, points, f and k (and the principal
    point if asked; k only if ``refine_extra_params``) to convergence;
    ``constant_cameras`` keep their intrinsics; a Cauchy loss of that scale
    if ``cauchy_scale_px`` is given (least squares otherwise). Returns the
    solved adjuster (its problem gives the covariance)."""
    ba = pycolmap.BundleAdjustmentOptions(
        refine_focal_length=True,
        refine_principal_point=refine_principal_point,
        refine_extra_params=refine_extra_params,
        print_summary=False,
    )
    _set_loss(ba, cauchy_scale_px)
    ba.ceres.solver_options.num_threads = num_threads
    ba.ceres.solver_options.max_num_iterations = 200
    config = pycolmap.BundleAdjustmentConfig()
    for image_id in reconstruction.reg_image_ids():
        config.add_image(image_id)
    for camera_id in constant_cameras:
        config.set_constant_cam_intrinsics(camera_id)
    config.fix_gauge(pycolmap.BundleAdjustmentGauge.TWO_CAMS_FROM_WORLD)
    # Not pycolmap.bundle_adjustment: it resets COLMAP's log level to INFO.
    adjuster = pycolmap.create_default_ceres_bundle_adjuster(ba, config, reconstruction)
    adjuster.solve()
    reconstruction.update_point_3d_errors()
    return adjuster


def _set_loss(ba: pycolmap.BundleAdjustmentOptions, cauchy_scale_px: float | None) -> None:
    """A Cauchy loss of that scale on ``ba``; least squares for None or a scale
    that is not positive (residuals of zero: nothing to down-weight, and
    Ceres's Cauchy loss at scale 0 makes every cost NaN)."""
    if cauchy_scale_px is not None and cauchy_scale_px > 0:
        ba.ceres.loss_function_type = pycolmap.LossFunctionType.CAUCHY
        ba.ceres.loss_function_scale = float(cauchy_scale_px)


def residual_scale(reconstruction) -> float:
    """The residuals' scale in pixels: the median point error over 1.1774,
    the median of a 2-D Gaussian's norm in sigmas (0 without points)."""
    errors = [p.error for p in reconstruction.points3D.values()]
    return float(np.median(errors)) / 1.1774 if errors else 0.0


def without_coherent_outliers(reconstruction, max_error_px: float, num_threads: int = -1):
    """A copy of ``reconstruction`` without the 3-D points whose mean
    reprojection error exceeds ``max_error_px`` (COLMAP's filter bound) at a
    robust optimum: a bundle adjustment, f and k free, with a Cauchy loss at
    the residuals' scale (median point error / 1.18, the median of a 2-D
    Gaussian's norm in sigmas). A coherent minority of wrong tracks, such as
    a moving hand's, pulls the least-squares optimum until it fits within the
    bound (on the rendered rig: 420 of 5 998 points, cam3's focal 3 % long);
    at the robust optimum it stays outside. Returns ``(copy, number deleted)``."""
    scale = residual_scale(reconstruction)
    out = copy.deepcopy(reconstruction)
    if not scale > 0:
        return out, 0
    robust = copy.deepcopy(reconstruction)
    refine_globally(robust, num_threads=num_threads, cauchy_scale_px=scale)
    bad = [pid for pid, p in robust.points3D.items() if not p.error <= max_error_px]
    for pid in bad:
        out.delete_point3D(pid)
    return out, len(bad)


def has_coherent_outliers(num_outliers: int, num_points: int) -> bool:
    """Whether the points beyond the bound at a robust optimum
    (:func:`without_coherent_outliers`) are a coherent minority rather than
    a few gross errors: at least ``MIN_COHERENT_OUTLIER_FRACTION`` of the
    points. Such a minority (a moving hand) has more tracks just within the
    bound, which pull the least-squares optimum (the rendered rig: 1.8-4.6 %
    beyond, cam3's focal 2 % long, ray error 1.0-1.4 deg; with the robust pass
    0.12-0.21 deg, rotation 0.26 -> 0.14-0.16 deg); then the refinement ends
    with a Cauchy loss. Without one the robust loss mostly costs accuracy, as
    it down-weights the rim, where a division camera misfits a real lens
    (forced on: courtyard rotation 0.044 -> 0.062 deg, ray 0.080 -> 0.050 deg;
    boofcv rotation 0.456 -> 0.535 deg, ray 0.862 -> 0.903 deg)."""
    return num_points > 0 and num_outliers >= MIN_COHERENT_OUTLIER_FRACTION * num_points


def _lambda_n(camera) -> float:
    s = max(camera.width, camera.height) / 2.0
    return float(camera.params[-1] * (s / camera.params[0]) ** 2)


def camera_drift(before, after, check_lambda: bool = True) -> str | None:
    """Why the refined camera ``after`` left ``before`` too far, or None:
    non-finite parameters, a focal change beyond ``MAX_FOCAL_CHANGE``, a λ_n
    change beyond ``MAX_LAMBDA_CHANGE`` (if ``check_lambda``: both are
    division cameras), or a principal point moved beyond
    ``MAX_PRINCIPAL_POINT_CHANGE`` of the image size."""
    if not np.all(np.isfinite(after.params)):
        return "non-finite parameters"
    f0, f1 = before.mean_focal_length(), after.mean_focal_length()
    if not abs(f1 / f0 - 1.0) <= MAX_FOCAL_CHANGE:
        return f"focal {f0:.1f} -> {f1:.1f} px"
    if check_lambda and not abs(_lambda_n(after) - _lambda_n(before)) <= MAX_LAMBDA_CHANGE:
        return f"lambda_n {_lambda_n(before):.3f} -> {_lambda_n(after):.3f}"
    dc = float(np.hypot(after.principal_point_x - before.principal_point_x,
                        after.principal_point_y - before.principal_point_y))
    if dc > MAX_PRINCIPAL_POINT_CHANGE * max(before.width, before.height):
        return f"principal point moved {dc:.1f} px"
    return None


def refine_with_guard(reconstruction, cache, options: pycolmap.IncrementalPipelineOptions,
                      free_principal_points=(), max_refinements: int = 10, robust: bool = False):
    """COLMAP's iterative global refinement (retriangulation, track completion
    and merging, global BA, filtering, repeated until the model settles) with
    f and k freed, and the principal points of ``free_principal_points``
    (camera ids) too; a camera that moves beyond ``MAX_FOCAL_CHANGE``,
    ``MAX_LAMBDA_CHANGE`` or ``MAX_PRINCIPAL_POINT_CHANGE`` from where mapping
    held it is held there instead (and the refinement redone). ``options`` are
    the mapping's own; ``robust`` adds the robust pass of :func:`_refined`.
    Returns the refined reconstruction (a new one) and ``{camera_id: reason}``
    of the cameras held."""
    trial = _refined(reconstruction, cache, options, (), set(free_principal_points), max_refinements, robust)
    held = {cid: why for cid, cam in trial.cameras.items() if (why := camera_drift(reconstruction.camera(cid), cam))}
    if not held:
        return trial, held
    for cid, why in held.items():
        log.warning("camera %d: bundle adjustment moved it too far (%s); keeping the calibrated camera", cid, why)
    return _refined(reconstruction, cache, options, held, set(free_principal_points) - set(held),
                    max_refinements, robust), held


def refine_choosing_principal_points(reconstruction, cache, options: pycolmap.IncrementalPipelineOptions,
                                     candidates, max_refinements: int = 10, robust: bool = False):
    """:func:`refine_with_guard` with the principal points of ``candidates``
    (camera ids) held, and freed where the data determines them: a freed
    point is kept only if it moved at least ``MIN_PRINCIPAL_POINT_SIGMAS``
    standard deviations (bundle-adjustment covariance) and the freed model's
    mean reprojection error is ``MIN_PRINCIPAL_POINT_GAIN`` lower. Returns
    ``(reconstruction, held, decision)``; ``decision`` holds the shifts in
    sigmas, the errors, the gain and the cameras freed."""
    fixed, held_fixed = refine_with_guard(reconstruction, cache, options, (), max_refinements, robust)
    decision = {"candidates": [int(c) for c in candidates], "freed": []}
    if not candidates:
        return fixed, held_fixed, decision
    free, held_free = refine_with_guard(reconstruction, cache, options, candidates, max_refinements, robust)
    sigmas = principal_point_shifts_in_sigmas(fixed, free, candidates, options.num_threads)
    significant = [c for c in candidates if sigmas.get(c, 0.0) >= MIN_PRINCIPAL_POINT_SIGMAS]
    if significant and set(significant) != set(candidates):
        free, held_free = refine_with_guard(reconstruction, cache, options, significant, max_refinements, robust)
    e_fixed, e_free = fixed.compute_mean_reprojection_error(), free.compute_mean_reprojection_error()
    gain = 1.0 - e_free / e_fixed if e_fixed > 0 else 0.0
    freed = significant if significant and gain >= MIN_PRINCIPAL_POINT_GAIN else []
    decision.update(freed=[int(c) for c in freed], shift_sigmas={str(c): v for c, v in sigmas.items()},
                    gain=float(gain), mean_reprojection_error_px={"held": float(e_fixed), "freed": float(e_free)})
    log.info("principal points freed for camera(s) %s: shifts %s sigmas, mean reprojection error %.4f -> %.4f px "
             "(%.2f %%): %s", ", ".join(map(str, candidates)), ", ".join(f"{v:.1f}" for v in sigmas.values()),
             e_fixed, e_free, 100.0 * gain, f"kept for {freed}" if freed else "held")
    return (free, held_free, decision) if freed else (fixed, held_fixed, decision)


def principal_point_shifts_in_sigmas(before, after, camera_ids, num_threads: int = -1) -> dict:
    """Per camera of ``camera_ids``: how far its principal point moved from
    ``before`` to ``after``, in standard deviations (Mahalanobis distance)
    under the covariance of a bundle adjustment of ``after`` with every
    intrinsic free; a camera whose covariance cannot be estimated moved 0."""
    rec = copy.deepcopy(after)
    rec.tear_down()  # the covariance needs every frame posed: a model keeps its unregistered images' frames
    adjuster = refine_globally(rec, refine_principal_point=True, num_threads=num_threads)
    cov = pycolmap.estimate_ba_covariance(pycolmap.BACovarianceOptions(), rec, adjuster)
    out = {}
    for cid in camera_ids:
        if not rec.exists_camera(cid):  # no registered image
            out[int(cid)] = 0.0
            continue
        cam = rec.camera(cid)
        C = None if cov is None else cov.get_other_params_cov(cam.params)
        idx = list(cam.principal_point_idxs())
        d = np.array([after.camera(cid).params[i] - before.camera(cid).params[i] for i in idx])
        try:
            m = float(np.sqrt(d @ np.linalg.solve(np.asarray(C)[np.ix_(idx, idx)], d)))
        except (TypeError, ValueError, IndexError, np.linalg.LinAlgError):
            m = 0.0
        out[int(cid)] = m if np.isfinite(m) else 0.0
    return out


def _refined(reconstruction, cache, options, constant_cameras, free_principal_points: set,
             max_refinements: int, robust: bool = False):
    """The least-squares refinement; if ``robust``, the same again with a
    Cauchy loss at the residuals' scale that it left (the principal points
    where it left them): see :func:`has_coherent_outliers`."""
    rec = copy.deepcopy(reconstruction)
    if constant_cameras:
        _refined_around(rec, cache, options, constant_cameras, bool(free_principal_points))
        if robust:
            _refined_around(rec, cache, options, constant_cameras, False, residual_scale(rec))
    elif free_principal_points:
        # Principal points are refined for every camera or none: refine them all,
        # put back the ones that were known (image circle), and settle again.
        known = {cid: (cam.principal_point_x, cam.principal_point_y) for cid, cam in rec.cameras.items()
                 if cid not in free_principal_points}
        iterative_refinement(rec, cache, options, True, max_refinements)
        if known or robust:
            for cid, (cx, cy) in known.items():
                rec.camera(cid).principal_point_x, rec.camera(cid).principal_point_y = cx, cy
            iterative_refinement(rec, cache, options, False, max_refinements,
                                 residual_scale(rec) if robust else None)
    else:
        iterative_refinement(rec, cache, options, False, max_refinements)
        if robust:
            iterative_refinement(rec, cache, options, False, max_refinements, residual_scale(rec))
    rec.update_point_3d_errors()
    return rec


def _refined_around(rec, cache, options, constant_cameras, refine_principal_point: bool,
                    cauchy_scale_px: float | None = None) -> None:
    # COLMAP's global refinement has no per-camera switch: adjust with those
    # cameras constant, retriangulate and filter around them, adjust again.
    mapper = pycolmap.IncrementalMapper(cache)
    mapper.begin_reconstruction(rec)
    refine_globally(rec, refine_principal_point, options.num_threads, constant_cameras,
                    cauchy_scale_px=cauchy_scale_px)
    mapper.complete_and_merge_tracks(options.get_triangulation())
    mapper.filter_points(options.get_mapper())
    refine_globally(rec, refine_principal_point, options.num_threads, constant_cameras,
                    cauchy_scale_px=cauchy_scale_px)
    mapper.end_reconstruction(False)


def iterative_refinement(rec, cache, options, refine_principal_point: bool = False,
                         max_refinements: int = 10, cauchy_scale_px: float | None = None) -> None:
    """COLMAP's iterative global refinement of ``rec`` in place (re-triangulation,
    track completion and merging, global BA with f and the distortion free,
    filtering, until it settles); ``options`` are the mapping's own; a Cauchy
    loss of that scale in the bundle adjustments if ``cauchy_scale_px``."""
    ba = options.get_global_bundle_adjustment()
    ba.refine_focal_length = ba.refine_extra_params = True
    ba.refine_principal_point = refine_principal_point
    _set_loss(ba, cauchy_scale_px)
    mapper = pycolmap.IncrementalMapper(cache)
    mapper.begin_reconstruction(rec)
    mapper.iterative_global_refinement(max_refinements, options.ba_global_max_refinement_change,
                                       options.get_mapper(), ba, options.get_triangulation())
    mapper.end_reconstruction(False)
