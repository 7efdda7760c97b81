"""The whole run: images → database → per-camera calibration → start →
mapping → outputs (:func:`reconstruct`), and the same features under our start
and COLMAP's two baselines side by side (:func:`compare`).

``init="radial"`` (ours): every camera calibrated from many pairs
(:mod:`radialinit.calibrate`), every pair re-verified with those cameras, the
initial pair chosen for parallax (:mod:`radialinit.start`), mapping with the
intrinsics held, then freed in a guarded global refinement (principal points
too, if asked, where no image circle gave them: :mod:`radialinit.mapping`).
When the calibration is not trustworthy, or the start fails, it runs COLMAP's default instead and says so (``init.fallback``).

``init="colmap"``: COLMAP's default (``SIMPLE_RADIAL``, focal 1.2·max(w, h),
no prior, its own initial pair). ``init="colmap-division"``: the same with a
``SIMPLE_DIVISION`` camera from k = 0.
"""

from __future__ import annotations

import logging
import shutil
import time
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path

import pycolmap

from radialinit._validate import check_positive
from radialinit.calibrate import CalibrationOptions, calibrate_cameras, summed_profile
from radialinit.database import (CAMERA_MODES, FeatureOptions, prepare_database, reverify_pairs, set_camera_model,
                                 some_names, usable_images, write_cameras)
from radialinit.errors import ReconstructionError
from radialinit.final_model import check_final_model, upgrade_models
from radialinit.mapping import (colmap_mapping, has_coherent_outliers, pipeline_options,
                               refine_choosing_principal_points, refine_with_guard, without_coherent_outliers)
from radialinit.outputs import MethodResult, check_output_dir, staged_output, write_result
from radialinit.progress import spinner
from radialinit.start import map_from_a_seed_that_grows, rank_initial_pairs

log = logging.getLogger(__name__)

INIT_METHODS = ("radial", "colmap", "colmap-division")
BASELINE_MODELS = {"colmap": "SIMPLE_RADIAL", "colmap-division": "SIMPLE_DIVISION"}


@dataclass
class ReconstructOptions:
    """Options of :func:`reconstruct`, :func:`compare` and
    :func:`radialinit.incremental_mapping`.

    Attributes
    ----------
    init : {"radial", "colmap", "colmap-division"}
        Our start (default), COLMAP's default (``SIMPLE_RADIAL``, no prior),
        or COLMAP's start with a ``SIMPLE_DIVISION`` camera from k = 0.
    camera_mode : {"single", "per-folder", "per-image"}
        One camera for all images, one per sub-folder, or one per image
        (applied to a given database's copy too).
    focal_prior : float or None
        A known focal length in pixels.
    num_threads : int
        Threads (-1: every core).
    seed : int
        Seed of every random step.
    threshold_px : float
        The two-view inlier threshold of the calibration, in distorted pixels.
    min_pair_inliers : int
        The verified inliers the initial pair needs.
    refine_principal_point : bool or None
        Our start, for every camera whose image circle did not give its
        principal point (at the image centre otherwise): ``None`` (default)
        frees it in the final refinement and keeps it only where the data
        determines it (``mapping.refine_choosing_principal_points``);
        ``True`` always frees it, ``False`` never. With a ``final_model``
        other than ``SIMPLE_DIVISION``, the upgraded cameras' principal points,
        those from an image circle too, are freed where the data determines
        them (``final_model.upgrade_model``) unless this is ``False``. The
        baselines keep COLMAP's default (held).
    robust_refinement : bool or None
        Our start: end the global refinement with a Cauchy loss at the
        residuals' scale. ``None`` (default) does where a coherent minority
        of outliers shows (``mapping.has_coherent_outliers``: a moving
        object's tracks), ``True`` always, ``False`` never. With a
        ``final_model`` other than ``SIMPLE_DIVISION``, ``None`` also ends the
        upgraded model robustly where every camera is upgraded
        (``final_model._robust_end``).
    final_model : str
        Our start: the model of the final cameras (:mod:`radialinit.final_model`):
        ``SIMPLE_DIVISION`` (default, the calibrated camera refined),
        ``DIVISION``, ``SIMPLE_FISHEYE``, ``FISHEYE``, ``OPENCV_FISHEYE``,
        ``RAD_TAN_THIN_PRISM_FISHEYE``, or ``auto`` (chosen per camera by
        held-out observations). The baselines ignore it.
    show_progress : bool
        Progress bars.
    overwrite : bool
        Replace an earlier run in the output folder (refused otherwise).
    skip_unreadable : bool
        Skip images that cannot be read, with a warning each (refused
        otherwise).
    modify_input_database : bool
        :func:`radialinit.incremental_mapping` only: work in the given
        database itself (its cameras and two-view geometries are rewritten)
        instead of a copy. :func:`reconstruct` and :func:`compare` never
        change a given database.
    features : radialinit.FeatureOptions
        SIFT extraction (``max_image_size``, ``max_num_features``, ``gpu``)
        and the matcher (``matcher``, ``sequential_overlap``,
        ``loop_detection``, ``vocab_tree``); a given database's features
        and matches are kept.
    """

    init: str = "radial"
    camera_mode: str = "single"
    focal_prior: float | None = None
    num_threads: int = -1
    seed: int = 0
    threshold_px: float = 2.0
    min_pair_inliers: int = 100
    refine_principal_point: bool | None = None
    robust_refinement: bool | None = None
    final_model: str = "SIMPLE_DIVISION"
    show_progress: bool = True
    overwrite: bool = False
    skip_unreadable: bool = False
    modify_input_database: bool = False
    features: FeatureOptions = field(default_factory=FeatureOptions)

    def check(self) -> "ReconstructOptions":
        """Validate every field; returns ``self``. Raises ValueError naming the field."""
        if self.init not in INIT_METHODS:
            raise ValueError(f"init must be one of {', '.join(INIT_METHODS)}, got {self.init!r}")
        if self.camera_mode not in CAMERA_MODES:
            raise ValueError(f"camera_mode must be one of {', '.join(CAMERA_MODES)}, got {self.camera_mode!r}")
        if self.focal_prior is not None:
            check_positive(self.focal_prior, "focal_prior")
        if not isinstance(self.num_threads, int) or self.num_threads == 0 or self.num_threads < -1:
            raise ValueError(f"num_threads must be a positive integer or -1, got {self.num_threads!r}")
        if not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {self.seed!r}")
        check_positive(self.threshold_px, "threshold_px")
        check_final_model(self.final_model)
        if not isinstance(self.min_pair_inliers, int) or self.min_pair_inliers < 8:
            raise ValueError(f"min_pair_inliers must be an integer >= 8, got {self.min_pair_inliers!r}")
        for name in ("refine_principal_point", "robust_refinement"):
            if getattr(self, name) not in (None, True, False):
                raise ValueError(f"{name} must be None (automatic), True or False, got {getattr(self, name)!r}")
        for name in ("show_progress", "overwrite", "skip_unreadable",
                     "modify_input_database"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if not isinstance(self.features, FeatureOptions):
            raise ValueError(f"features must be a radialinit.FeatureOptions, got {self.features!r}")
        self.features.check()
        return self


@contextmanager
def _step(name: str, timings: dict):
    """Log a pipeline step and record its duration in ``timings``."""
    log.info("%s ...", name)
    t = time.perf_counter()
    yield
    timings[name] = round(time.perf_counter() - t, 3)
    log.debug("%s: %.2f s", name, timings[name])


def map_database(database, image_dir, opts: ReconstructOptions, cancellation_token=None) -> MethodResult:
    """Run one initialisation method on a prepared database.

    Parameters
    ----------
    database : path
        A database with features and matches; it is changed (cameras,
        two-view geometries).
    image_dir : path
        The images (for the image circles and COLMAP's image path).
    opts : ReconstructOptions
        ``opts.init`` picks the method.
    cancellation_token : pycolmap.CancellationToken, optional

    Returns
    -------
    MethodResult
        The models (largest first), ``init_info`` (what ``summary.json``'s
        ``init`` holds), the runtime and, for ours, the per-camera λ votes.
    """
    t0 = time.perf_counter()
    if opts.init != "radial":
        models = _colmap_baseline(database, image_dir, opts, opts.init)
        return MethodResult(opts.init, models, {"method": opts.init, "fallback": None}, time.perf_counter() - t0)
    models, info, votes = _radial_mapping(database, image_dir, opts, cancellation_token)
    return MethodResult("radial", models, info, time.perf_counter() - t0, votes)


def _colmap_baseline(database, image_dir, opts: ReconstructOptions, init: str, reverify: bool = False) -> list:
    """COLMAP's own start with its own camera (no prior: its verification is
    then the one :func:`prepare_database` already ran, unless ``reverify``)."""
    set_camera_model(database, BASELINE_MODELS[init])
    if reverify:
        reverify_pairs(database, opts.num_threads, opts.seed, show_progress=opts.show_progress)
    with _step(f"incremental mapping ({init})", {}):
        return colmap_mapping(database, pipeline_options(opts.num_threads, opts.seed, image_dir), opts.show_progress)


def _calibration_options(opts: ReconstructOptions) -> CalibrationOptions:
    return CalibrationOptions(threshold_px=opts.threshold_px, num_threads=opts.num_threads, seed=opts.seed)


def _lambda_votes(calib: dict, evidence, copts: CalibrationOptions) -> dict:
    """Per camera: the summed clipped λ profiles of its voting pairs, and the λ chosen (for the report)."""
    out = {}
    for cid, cal in calib.items():
        profiles = [v.profile for e in evidence for v in e.votes if v.camera_id == cid and v.lambda_informative]
        if profiles:
            cost = summed_profile(profiles, copts.profile_clip)
            out[int(cid)] = {"lambda": copts.grid.tolist(), "cost": cost.tolist(), "chosen": cal.lambda_n,
                             "num_pairs": len(profiles)}
    return out


def _radial_mapping(database, image_dir, opts: ReconstructOptions, cancellation_token):
    timings: dict = {}
    info: dict = {"method": "radial", "timings_s": timings}
    copts = _calibration_options(opts)
    with _step("calibrating every camera from many pairs", timings):
        calib, evidence, stats = calibrate_cameras(database, image_dir, copts, opts.show_progress)
    if opts.focal_prior is not None:
        for cal in calib.values():
            cal.focal, cal.num_focal_pairs = float(opts.focal_prior), 0
            if cal.alternative is not None:
                cal.alternative.focal = float(opts.focal_prior)
            if cal.lambda_n is not None:
                cal.trusted, cal.reason = True, ""
    info.update(calibration={str(c): cal.to_dict() for c, cal in calib.items()}, calibration_stats=stats,
                pairs=[e.to_dict() for e in evidence])
    votes = _lambda_votes(calib, evidence, copts)
    untrusted = [cal for cal in calib.values() if not cal.trusted]
    if untrusted:
        reason = "; ".join(f"camera {c.camera_id}: {c.reason}" for c in untrusted)
        return _fallback(database, image_dir, opts, info, f"calibration not trustworthy ({reason})", False), info, votes
    if any(cal.alternative is not None for cal in calib.values()):
        with _step("settling ambiguous lambdas with more than two views", timings):
            calib = _settle_ambiguities(database, image_dir, opts, calib, info, cancellation_token)
        info["calibration"] = {str(c): cal.to_dict() for c, cal in calib.items()}
        votes = _lambda_votes(calib, evidence, copts)
    cams = [cal.camera() for cal in calib.values()]
    with _step("start and incremental mapping, intrinsics held", timings):
        try:
            init, cache, models, passed_over = _held_mapping(database, image_dir, opts, cams, cancellation_token)
        except ReconstructionError as e:
            return _fallback(database, image_dir, opts, info, f"seeding failed: {e}"), info, votes
    if init is None:
        return _fallback(database, image_dir, opts, info, "no verified pair with enough inliers and parallax"), \
            info, votes
    info["initial_pair"] = init.to_dict()
    info["initial_pairs_passed_over"] = passed_over
    if not models:
        return _fallback(database, image_dir, opts, info, "mapping from our initial pair registered nothing"), \
            info, votes
    po_free = pipeline_options(opts.num_threads, opts.seed, image_dir, cams, refine_intrinsics=True)
    refined = _refine(models, cache, po_free, calib, opts, info, timings)
    info["cameras_kept_calibrated"] = {str(c): why for _, kept, _ in refined for c, why in kept.items()}
    info["fallback"] = None
    models = [rec for rec, _, _ in refined]
    if opts.final_model != "SIMPLE_DIVISION":
        with _step(f"final camera model ({opts.final_model})", timings):
            models, info["final_model"] = upgrade_models(models, cache, po_free, opts.final_model, calib, opts.seed,
                                                         [True if robust else opts.robust_refinement
                                                          for _, _, robust in refined],
                                                         opts.refine_principal_point)
    return models, info, votes


def _refine(models, cache, options, calib: dict, opts: ReconstructOptions, info: dict, timings: dict) -> list:
    """The guarded global refinement of every model, with the principal points
    that no image circle gave freed, held or chosen by the data
    (``opts.refine_principal_point`` True, False or None), ending with a
    robust loss where a coherent minority of outliers shows. Returns
    ``(model, cameras held, robust)`` per model."""
    refine_principal_point = opts.refine_principal_point
    candidates = [int(cid) for cid, cal in calib.items() if cal.principal_point_source != "image circle"]
    out, decisions = [], []
    bound = options.get_mapper().filter_max_reproj_error
    with _step("global refinement, intrinsics freed", timings), \
            spinner("global refinement (bundle adjustment)", opts.show_progress):
        for k, rec in enumerate(models):
            num_points = rec.num_points3D()
            rec, num_outliers = without_coherent_outliers(rec, bound, opts.num_threads)
            robust = has_coherent_outliers(num_outliers, num_points) if opts.robust_refinement is None \
                else opts.robust_refinement
            if k == 0:
                info["num_points_outside_the_bound_at_a_robust_optimum"] = num_outliers
                info["robust_refinement"] = robust
            if num_outliers:
                log.info("%d of %d points beyond %.0f px at a robust optimum deleted before the refinement%s",
                         num_outliers, num_points, bound, "; it ends with a Cauchy loss" if robust else "")
            if refine_principal_point is None:
                rec, held, decision = refine_choosing_principal_points(rec, cache, options, candidates,
                                                                       robust=robust)
            else:
                free = candidates if refine_principal_point else []
                rec, held = refine_with_guard(rec, cache, options, free, robust=robust)
                decision = {"candidates": candidates, "freed": free}
            out.append((rec, held, robust))
            decisions.append(decision)
    mode = {None: "auto", True: "always", False: "never"}[refine_principal_point]
    info["principal_point_refinement"] = {"mode": mode, **decisions[0]}
    return out


def _held_mapping(database, image_dir, opts: ReconstructOptions, cameras, cancellation_token=None):
    """``cameras`` written, every pair re-verified with them, the initial pair
    chosen and seeded (the best pair whose seed grows), incremental mapping
    with the intrinsics held. Returns ``(initial_pair, database_cache, models,
    passed_over)``, ``passed_over`` the better pairs and why;
    ``(None, None, [], [])`` when no pair qualifies; raises
    ReconstructionError when seeding fails."""
    write_cameras(database, cameras)
    reverify_pairs(database, opts.num_threads, opts.seed, cancellation_token, compute_relative_pose=True,
                   show_progress=opts.show_progress)
    candidates = rank_initial_pairs(database, opts.min_pair_inliers)
    if not candidates:
        return None, None, [], []
    po = pipeline_options(opts.num_threads, opts.seed, image_dir, cameras, refine_intrinsics=False)
    init, cache, models, passed_over = map_from_a_seed_that_grows(database, candidates, po, opts.show_progress)
    log.info("initial pair %s / %s: %d inliers, median triangulation angle %.1f deg%s", *init.image_names,
             init.num_inliers, init.tri_angle_deg,
             f" ({len(passed_over)} better pairs passed over: their seeds did not grow)" if passed_over else "")
    return init, cache, models, passed_over


def _settle_ambiguities(database, image_dir, opts: ReconstructOptions, calib: dict, info: dict,
                        cancellation_token=None, max_cameras: int = 3) -> dict:
    """Where the pairs leave a camera's λ between two modes (``alternative``),
    map the whole set with each candidate, the intrinsics held, on a copy of
    the database, and keep the one that registers the most images, then
    explains the most observations: more than two views decide."""
    ambiguous = [cal for cal in calib.values() if cal.alternative is not None][:max_cameras]
    candidates = [calib] + [{**calib, cal.camera_id: cal.alternative} for cal in ambiguous]
    trials = []
    for k, cand in enumerate(candidates):
        trial_db = Path(database).with_name(f"lambda_trial_{k}.db")
        shutil.copyfile(database, trial_db)
        try:
            _, _, models, _ = _held_mapping(trial_db, image_dir, replace(opts, show_progress=False),
                                         [cal.camera() for cal in cand.values()], cancellation_token)
        except ReconstructionError:
            models = []
        finally:
            for suffix in ("", "-wal", "-shm"):
                Path(f"{trial_db}{suffix}").unlink(missing_ok=True)
        best = models[0] if models else None
        trials.append({"lambda_n": {str(c): cal.lambda_n for c, cal in cand.items()},
                       "num_registered_images": best.num_reg_images() if best else 0,
                       "num_observations": best.compute_num_observations() if best else 0,
                       "mean_reprojection_error_px": best.compute_mean_reprojection_error() if best else None})
    # The support, as RANSAC counts it: the observations the held cameras explain within COLMAP's
    # reprojection bound (not their mean error: a wrong λ loses the rim's points and fits the rest).
    score = [(t["num_registered_images"], t["num_observations"]) for t in trials]
    chosen = max(range(len(trials)), key=lambda k: (score[k], -k))  # a tie keeps the pairs' own choice
    for t in trials:
        log.info("lambda candidates %s: %d images, %d observations", t["lambda_n"], t["num_registered_images"],
                 t["num_observations"])
    info["lambda_candidates"] = trials
    info["lambda_candidate_chosen"] = chosen
    return candidates[chosen]


def _fallback(database, image_dir, opts: ReconstructOptions, info: dict, reason: str, cameras_written=True) -> list:
    """COLMAP's default start (``SIMPLE_RADIAL``, no prior) instead of ours."""
    log.warning("using COLMAP's default initialisation (SIMPLE_RADIAL) instead of ours: %s", reason)
    info["fallback"] = reason
    info["fallback_method"] = "colmap"
    return _colmap_baseline(database, image_dir, opts, "colmap", reverify=cameras_written)


def _check_paths(image_dir, output_dir, opts: ReconstructOptions, database=None, ground_truth=None) -> None:
    """Everything about the paths that can be checked before OUTPUT_DIR is touched."""
    if Path(output_dir).resolve() == Path(image_dir).resolve():
        raise ReconstructionError("OUTPUT_DIR must not be the image folder")
    check_output_dir(output_dir, opts.overwrite,
                     inputs=[("IMAGE_DIR", image_dir), ("--database", database), ("--ground-truth", ground_truth)])


def _prepare(db, image_dir, sizes: dict, opts: ReconstructOptions, database, cancellation_token) -> dict:
    return prepare_database(db, image_dir, list(sizes), opts.camera_mode, opts.num_threads, opts.seed, database,
                            cancellation_token, image_sizes=sizes, features=opts.features,
                            show_progress=opts.show_progress)


def reconstruct(image_dir, output_dir, options: ReconstructOptions | None = None, database=None,
                cancellation_token=None) -> dict:
    """Images → ``output_dir/{database.db, sparse/<i>/, summary.json}``.

    Every input is checked before ``output_dir`` is touched; the images and
    a given ``database`` are only read.

    Parameters
    ----------
    image_dir : str or Path
        The image folder (searched recursively).
    output_dir : str or Path
        Where to write (created if missing; written atomically). A folder
        holding another run is refused unless ``options.overwrite``; an
        ``INCOMPLETE`` one (interrupted) is replaced.
    options : ReconstructOptions, optional
    database : str or Path, optional
        A COLMAP database of exactly these images whose features and matches
        are reused (copied; matched if it has no matches; its images
        regrouped into cameras as ``options.camera_mode`` says).
    cancellation_token : pycolmap.CancellationToken, optional
        Stops COLMAP's steps when cancelled.

    Returns
    -------
    dict
        The content of ``summary.json``.

    Raises
    ------
    ReconstructionError
        A problem with the inputs or no model (the message says which).
    ValueError
        Invalid options.
    """
    opts = (options or ReconstructOptions()).check()
    t0 = time.perf_counter()
    _check_paths(image_dir, output_dir, opts, database)
    sizes, skipped = usable_images(image_dir, opts.camera_mode, opts.skip_unreadable, database, opts.features)
    with staged_output(output_dir, opts.overwrite) as stage:
        db = stage / "database.db"
        features = _prepare(db, image_dir, sizes, opts, database, cancellation_token)
        features_s = time.perf_counter() - t0
        result = map_database(db, image_dir, opts, cancellation_token)
        if not result.models:
            raise ReconstructionError(f"--init {opts.init}: no image pair could initialise a model "
                                      "(too few matches or too little parallax)")
        summary = write_result(stage, result, len(sizes), time.perf_counter() - t0,
                               {"features_runtime_s": features_s, "skipped_images": skipped, "features": features})
    return summary


def compare(image_dir, output_dir, options: ReconstructOptions | None = None, ground_truth=None, database=None,
            cancellation_token=None) -> dict:
    """Our initialisation and both COLMAP baselines on the same features.

    Writes ``output_dir/database.db`` (the shared features and matches),
    ``output_dir/<method>/{sparse/, summary.json}`` (each method's working
    copy of the database is deleted when it is done), ``report.html`` and
    ``report.json``, replacing an earlier run entirely
    (with ``options.overwrite``, see :func:`reconstruct`).

    Parameters
    ----------
    image_dir, output_dir, options, database, cancellation_token
        As for :func:`reconstruct` (``options.init`` is ignored).
    ground_truth : str or Path, optional
        A COLMAP model folder (cameras/images ``.txt`` or ``.bin``) of these
        images: the report then gives pose and calibration errors. At least
        one of its image names must be one of the images.

    Returns
    -------
    dict
        The content of ``report.json``.

    Raises
    ------
    ReconstructionError
        A problem with the inputs (the message says which).
    ValueError
        Invalid options.
    """
    from radialinit.report import write_report

    opts = (options or ReconstructOptions()).check()
    t0 = time.perf_counter()
    _check_paths(image_dir, output_dir, opts, database, ground_truth)
    sizes, skipped = usable_images(image_dir, opts.camera_mode, opts.skip_unreadable, database, opts.features)
    gt = _read_ground_truth(ground_truth, list(sizes)) if ground_truth is not None else None
    with staged_output(output_dir, opts.overwrite) as stage:
        shared_db = stage / "database.db"
        features = _prepare(shared_db, image_dir, sizes, opts, database, cancellation_token)
        features_s = time.perf_counter() - t0
        methods = {}
        for init in INIT_METHODS:
            log.info("%s ...", init)
            sub = stage / init
            sub.mkdir()
            # A working copy per method (each rewrites cameras and two-view geometries), deleted when
            # the method is done: the shared database.db is the one kept.
            work_db = sub / "database.db"
            shutil.copyfile(shared_db, work_db)
            try:
                result = map_database(work_db, image_dir, replace(opts, init=init), cancellation_token)
            finally:
                for suffix in ("", "-wal", "-shm", "-journal"):
                    Path(f"{work_db}{suffix}").unlink(missing_ok=True)
            summary = write_result(sub, result, len(sizes), features_s + result.runtime_s,
                                   {"features_runtime_s": features_s, "skipped_images": skipped, "features": features})
            methods[init] = (result.models, summary, result.lambda_votes)
        report = write_report(stage, image_dir, methods, gt, ground_truth_path=ground_truth)
    return report


def _read_ground_truth(path, image_names=None):
    """The ground-truth model; with ``image_names``, refused when none of its
    images is one of them (another scene), and a warning for those it lacks."""
    p = Path(path)
    if not p.is_dir() or not any((p / f).exists() for f in ("images.txt", "images.bin")):
        raise ReconstructionError(f"ground truth {p} is not a COLMAP model folder (cameras/images .txt or .bin)")
    try:
        gt = pycolmap.Reconstruction(str(p))
    except Exception as e:
        raise ReconstructionError(f"cannot read ground truth {p}: {e}") from None
    if image_names is not None:
        gt_names = {im.name for im in gt.images.values()}
        ours = set(image_names)
        if not gt_names & ours:
            raise ReconstructionError(
                f"ground truth {p} is not of these images: none of its {len(gt_names)} image names "
                f"({some_names(gt_names)}) is one of the {len(ours)} images ({some_names(ours)})")
        lacking = ours - gt_names
        if lacking:
            log.warning("ground truth %s lacks %d of the images (%s): their errors are not measured", p,
                        len(lacking), some_names(lacking))
    return gt
