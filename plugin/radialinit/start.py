"""The start: the initial pair, chosen for parallax with the calibrated cameras,
and the reconstruction seeded with it.

After every pair was re-verified with our cameras (which carry a focal prior,
so COLMAP estimates E on their bearing rays, with our λ), each verified pair
has a relative pose and a median triangulation angle. The initial pair is the
one with the most inliers among those that see the scene under a large enough
angle; the angle bound is relaxed step by step when no pair reaches it. A
seed whose model COLMAP's mapping leaves at the pair alone is passed over for
the next pair in that order.
"""

from __future__ import annotations

import copy
import logging
from dataclasses import dataclass

import numpy as np
import pycolmap

from radialinit.database import open_database
from radialinit.errors import ReconstructionError
from radialinit.mapping import continue_mapping, database_cache

log = logging.getLogger(__name__)

__all__ = ["InitialPair", "rank_initial_pairs", "choose_initial_pair", "seed_reconstruction",
           "map_from_a_seed_that_grows", "TRI_ANGLE_STEPS_DEG"]

TRI_ANGLE_STEPS_DEG = (16.0, 8.0, 4.0, 2.0)
MIN_SEED_POINTS = 50  # multi-view points the seed needs before it takes two-view tracks too
MAX_SEEDS = 5  # initial pairs mapped from before the first one's mapping is kept
POSED_CONFIGS = ("CALIBRATED", "UNCALIBRATED", "PLANAR", "PLANAR_OR_PANORAMIC")  # with a translation


@dataclass
class InitialPair:
    """A verified pair and its ``cam2_from_cam1`` (|t| = 1) from the database."""

    image_id1: int
    image_id2: int
    image_names: tuple[str, str]
    num_inliers: int
    tri_angle_deg: float
    min_tri_angle_deg: float  # the bound it was chosen under
    R: np.ndarray
    t: np.ndarray

    @property
    def cam2_from_cam1(self) -> pycolmap.Rigid3d:
        return pycolmap.Rigid3d(pycolmap.Rotation3d(self.R), self.t.reshape(3, 1))

    def to_dict(self) -> dict:
        return {"pair": list(self.image_names), "image_ids": [self.image_id1, self.image_id2],
                "num_inliers": self.num_inliers, "tri_angle_deg": self.tri_angle_deg,
                "min_tri_angle_deg": self.min_tri_angle_deg}


def triangulation_angles_deg(rays1, rays2, R, t) -> np.ndarray:
    """Angle at each point between its two viewing rays (unit rays in each
    camera's frame, ``cam2_from_cam1 = (R, t)``), the point being the midpoint
    of the rays' closest approach; NaN for a point behind either camera.
    In camera 2's frame, camera 1 sits at t and looks along ``a = R r1``."""
    a, b, t = np.asarray(rays1) @ np.asarray(R).T, np.asarray(rays2), np.asarray(t, float).reshape(3)
    ab, at, bt = np.einsum("ij,ij->i", a, b), a @ t, b @ t
    with np.errstate(divide="ignore", invalid="ignore"):
        # argmin |t + d1 a - d2 b|² (normal equations)
        d1 = (ab * bt - at) / (1.0 - ab**2)
        d2 = (bt - ab * at) / (1.0 - ab**2)
        X = 0.5 * (t + d1[:, None] * a + d2[:, None] * b)
        v1, v2 = X - t, X
        cos = np.einsum("ij,ij->i", v1, v2) / (np.linalg.norm(v1, axis=1) * np.linalg.norm(v2, axis=1))
    angles = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    return np.where((d1 > 0) & (d2 > 0), angles, np.nan)


def _verified_pairs(database) -> tuple[list[tuple], dict]:
    """``(id1, id2, num_inliers, median_tri_angle_deg, R, t)`` of every pair with a relative pose."""
    rows = []
    with open_database(database) as db:
        images = {im.image_id: im for im in db.read_all_images()}
        cameras = {c.camera_id: c for c in db.read_all_cameras()}
        pair_ids, counts = db.read_two_view_geometry_num_inliers()
        for pair_id, n in zip(pair_ids, counts):
            id1, id2 = pycolmap.pair_id_to_image_pair(pair_id)
            g = db.read_two_view_geometry(id1, id2)
            pose = g.cam2_from_cam1
            if pose is None or pycolmap.TwoViewGeometryConfiguration(g.config).name not in POSED_CONFIGS:
                continue
            t = np.asarray(pose.translation, float).reshape(3)
            if not np.linalg.norm(t) > 0:
                continue
            m = np.asarray(g.inlier_matches, dtype=np.int64).reshape(-1, 2)
            k1, k2 = db.read_keypoints(id1)[m[:, 0], :2], db.read_keypoints(id2)[m[:, 1], :2]
            r1 = cameras[images[id1].camera_id].cam_ray_from_img(k1.astype(float))
            r2 = cameras[images[id2].camera_id].cam_ray_from_img(k2.astype(float))
            R = np.asarray(pose.rotation.matrix())
            angles = triangulation_angles_deg(_unit(r1), _unit(r2), R, t / np.linalg.norm(t))
            angle = float(np.nanmedian(angles)) if np.isfinite(angles).any() else 0.0
            rows.append((int(id1), int(id2), int(n), angle, R, t / np.linalg.norm(t)))
    return rows, {i: im.name for i, im in images.items()}


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def rank_initial_pairs(database, min_inliers: int = 100, tri_angle_steps=TRI_ANGLE_STEPS_DEG) -> list[InitialPair]:
    """Every verified pair with at least ``min_inliers``, best first: those
    whose median triangulation angle reaches the first bound of
    ``tri_angle_steps`` by inliers, then those reaching the next bound, …"""
    rows, names = _verified_pairs(database)
    ranked, taken = [], set()
    for bound in tri_angle_steps:
        ok = [r for r in rows if r[2] >= min_inliers and r[3] >= bound and (r[0], r[1]) not in taken]
        for id1, id2, n, angle, R, t in sorted(ok, key=lambda r: (-r[2], -r[3], r[0], r[1])):
            ranked.append(InitialPair(id1, id2, (names[id1], names[id2]), n, angle, bound, R, t))
            taken.add((id1, id2))
    return ranked


def choose_initial_pair(database, min_inliers: int = 100, tri_angle_steps=TRI_ANGLE_STEPS_DEG) -> InitialPair | None:
    """The verified pair with the most inliers whose median triangulation angle
    reaches the first reachable bound of ``tri_angle_steps``; None if none does."""
    ranked = rank_initial_pairs(database, min_inliers, tri_angle_steps)
    return ranked[0] if ranked else None


def seed_reconstruction(database, init: InitialPair, options: pycolmap.IncrementalPipelineOptions, cache=None):
    """Register ``init``'s pair with its verified pose and the database cameras
    through ``IncrementalMapper``, triangulate, run a global BA. Returns
    ``(database_cache, reconstruction_manager)`` for
    :func:`radialinit.mapping.continue_mapping` (``cache``, when given, is
    the database's, reused); raises ReconstructionError if too little
    triangulates."""
    if cache is None:
        cache = database_cache(database, options)
    manager = pycolmap.ReconstructionManager()
    rec = manager.get(manager.add())
    mapper = pycolmap.IncrementalMapper(cache)
    mapper.begin_reconstruction(rec)
    mapper_options = options.get_mapper()
    # Positional: the binding's keyword names are shifted.
    mapper.register_initial_image_pair(mapper_options, init.image_id1, init.image_id2, init.cam2_from_cam1)
    tri = options.get_triangulation()
    # As COLMAP does, only points that more images see: those seen by the pair alone have the
    # pair's small parallax, and on three views (the courtyard excerpt) they pull the final
    # focal 2 % off (ray error 0.07° -> 0.51°). A sparse set may have too few of the others:
    # then the pair's own tracks too (the real 200° set: 3 points without them).
    for ignore_two_view_tracks in (True, False):
        tri.ignore_two_view_tracks = ignore_two_view_tracks
        for image_id in (init.image_id1, init.image_id2):
            mapper.triangulate_image(tri, image_id)
        if rec.num_points3D() >= MIN_SEED_POINTS:
            break
    if rec.num_points3D() < 16:
        mapper.end_reconstruction(True)
        raise ReconstructionError(f"the initial pair triangulated only {rec.num_points3D()} points")
    mapper.adjust_global_bundle(mapper_options, options.get_global_bundle_adjustment())
    mapper.filter_points(mapper_options)
    mapper.end_reconstruction(False)
    return cache, manager


def map_from_a_seed_that_grows(database, candidates: list[InitialPair], options: pycolmap.IncrementalPipelineOptions,
                               show_progress: bool = False, max_seeds: int = MAX_SEEDS):
    """Seed the best of ``candidates`` and let COLMAP map from it; where the
    seed's model ends with the pair alone, seed the next. A pair can have many
    inliers and parallax and still share too few points with the other images
    (two-view tracks of a pair that nothing else sees): COLMAP then leaves the
    seed a two-image model and grows the main model from a start of its own.
    Returns ``(initial_pair, database_cache, models, passed_over)``,
    ``passed_over`` saying why each better pair was passed over. When none of
    the first ``max_seeds`` seeds grows, the first mapping is kept (its pair
    not listed). Raises ReconstructionError when none seeds."""
    cache, passed_over, first = None, [], None
    seeded = 0
    for init in candidates:
        if seeded == max_seeds:
            break
        try:
            cache, manager = seed_reconstruction(database, init, options, cache)
        except ReconstructionError as e:
            passed_over.append({**init.to_dict(), "reason": str(e)})
            continue
        seeded += 1
        seed = manager.get(0)  # the same object once mapped: COLMAP's other models may hold the pair too
        # After the first mapping, the seed's model alone until it has grown: a seed that does not
        # grow then costs no second mapping of everything else.
        models = continue_mapping(cache, manager, options if first is None else _one_model(options), show_progress)
        size = seed.num_reg_images()
        if size > 2:
            if first is not None:
                models = continue_mapping(cache, manager, options, show_progress)  # models of what is left
            return init, cache, models, passed_over
        log.info("the seed of %s / %s did not grow (a model of %d images): trying the next pair",
                 *init.image_names, size)
        passed_over.append({**init.to_dict(), "reason": f"its model ended with {size} images"})
        first = first or (init, models)
    if first is None:
        raise ReconstructionError("; ".join(f"{'/'.join(r['pair'])}: {r['reason']}" for r in passed_over)
                                  or "no initial pair to seed")
    init, models = first
    log.warning("no seed of %d initial pairs grew beyond its pair: keeping the first, %s / %s", seeded,
                *init.image_names)
    return init, cache, models, [r for r in passed_over if r["image_ids"] != [init.image_id1, init.image_id2]]


def _one_model(options: pycolmap.IncrementalPipelineOptions) -> pycolmap.IncrementalPipelineOptions:
    one = copy.deepcopy(options)
    one.max_num_models = 1
    return one
