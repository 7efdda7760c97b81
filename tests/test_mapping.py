"""Mapping: the guarded refinement that frees the intrinsics after mapping."""

import copy

import numpy as np
import pycolmap
import pytest

from radialinit import mapping, report
from radialinit.database import extract_and_match, open_database, quiet_colmap
from radialinit.start import choose_initial_pair, seed_reconstruction
from room_data import ROOM, verified_room_database
from wrong_tracks import with_coherent_wrong_tracks

THREADS = 2

quiet_colmap()


@pytest.fixture(scope="module")
def room_model(tmp_path_factory):
    """Six room images mapped with the true camera held; returns (model, cache, options)."""
    db = tmp_path_factory.mktemp("mapping_room") / "database.db"
    cam = verified_room_database(db, [f"room_{i:02d}.jpg" for i in range(2, 8)], THREADS)
    po = mapping.pipeline_options(THREADS, 0, ROOM / "images", [cam], refine_intrinsics=False)
    cache, manager = seed_reconstruction(db, choose_initial_pair(db), po)
    (model,) = mapping.continue_mapping(cache, manager, po)
    free = mapping.pipeline_options(THREADS, 0, ROOM / "images", [cam], refine_intrinsics=True)
    return model, cache, free


def test_refinement_frees_the_intrinsics_within_the_guard(room_model):
    model, cache, po = room_model
    start = copy.deepcopy(model)
    start.camera(1).params = [315.0, 320.0, 240.0, -0.36]  # 5 % off: refinement may move it back
    refined, held = mapping.refine_with_guard(start, cache, po)
    assert held == {}
    assert refined.camera(1).params[0] == pytest.approx(300.0, rel=0.01)
    assert start.camera(1).params[0] == 315.0  # the input is not changed
    errs = report.ground_truth_errors(refined, ROOM / "ground_truth")
    assert errs["rotation_error_deg_median"] < 0.3 and errs["ray_angle_error_deg_mean"] < 0.1


def test_a_zero_robust_scale_falls_back_to_least_squares(room_model):
    model, _, _ = room_model
    start = copy.deepcopy(model)
    start.camera(1).params = [315.0, 320.0, 240.0, -0.36]
    mapping.refine_globally(start, num_threads=THREADS, cauchy_scale_px=0.0)  # Ceres would fail on a NaN cost
    assert start.camera(1).params[0] == pytest.approx(300.0, rel=0.01)


def test_a_camera_moved_beyond_its_bounds_is_held(room_model):
    model, cache, po = room_model
    start = copy.deepcopy(model)
    start.camera(1).params = [500.0, 320.0, 240.0, -0.36 * (500 / 300) ** 2]  # same λ_n, focal 67 % off
    refined, held = mapping.refine_with_guard(start, cache, po)
    assert list(held) == [1] and "focal" in held[1]
    assert refined.camera(1).params[0] == 500.0  # kept where mapping held it
    assert refined.num_reg_images() == start.num_reg_images()


def test_moved_measures_focal_and_lambda():
    a = pycolmap.Camera(model="SIMPLE_DIVISION", width=640, height=480, params=[300.0, 320.0, 240.0, -0.36])
    b = copy.copy(a)
    b.params = [310.0, 320.0, 240.0, -0.36]
    assert mapping.camera_drift(a, b) is None
    b.params = [300.0, 320.0, 240.0, -0.36 + 0.6 * (300 / 320) ** 2]
    assert "lambda_n" in mapping.camera_drift(a, b)


def test_principal_point_is_refined_only_where_asked(room_model):
    model, cache, po = room_model
    start = copy.deepcopy(model)
    start.camera(1).params = [300.0, 326.0, 244.0, -0.36]  # 7 px off the true (320, 240)
    held_pp, _ = mapping.refine_with_guard(start, cache, po)
    assert (held_pp.camera(1).principal_point_x, held_pp.camera(1).principal_point_y) == (326.0, 244.0)
    freed, held = mapping.refine_with_guard(start, cache, po, free_principal_points=[1])
    assert held == {}
    cam = freed.camera(1)
    assert abs(cam.principal_point_x - 320.0) < 1.5 and abs(cam.principal_point_y - 240.0) < 1.5


def test_a_principal_point_off_by_7_px_is_freed_by_the_data(room_model):
    model, cache, po = room_model
    start = copy.deepcopy(model)
    start.camera(1).params = [300.0, 326.0, 244.0, -0.36]  # 7 px off the true (320, 240)
    refined, held, decision = mapping.refine_choosing_principal_points(start, cache, po, [1])
    assert held == {} and decision["freed"] == [1]
    assert decision["shift_sigmas"]["1"] >= mapping.MIN_PRINCIPAL_POINT_SIGMAS
    assert decision["gain"] >= mapping.MIN_PRINCIPAL_POINT_GAIN
    cam = refined.camera(1)
    assert abs(cam.principal_point_x - 320.0) < 1.5 and abs(cam.principal_point_y - 240.0) < 1.5


def test_a_right_principal_point_stays_held(room_model):
    model, cache, po = room_model
    refined, _, decision = mapping.refine_choosing_principal_points(copy.deepcopy(model), cache, po, [1])
    assert decision["freed"] == []
    assert decision["shift_sigmas"]["1"] < mapping.MIN_PRINCIPAL_POINT_SIGMAS
    assert (refined.camera(1).principal_point_x, refined.camera(1).principal_point_y) == (320.0, 240.0)


def test_shifts_in_sigmas_grow_with_the_shift(room_model):
    model, _, _ = room_model
    moved = copy.deepcopy(model)
    moved.camera(1).principal_point_x += 5.0
    near, same = copy.deepcopy(model), copy.deepcopy(model)
    near.camera(1).principal_point_x += 0.5
    s_same = mapping.principal_point_shifts_in_sigmas(model, same, [1], THREADS)[1]
    s_moved = mapping.principal_point_shifts_in_sigmas(model, moved, [1], THREADS)[1]
    s_near = mapping.principal_point_shifts_in_sigmas(model, near, [1], THREADS)[1]
    assert s_same == 0.0 and 0.0 < s_near < s_moved


def test_shifts_in_sigmas_take_a_model_with_an_unregistered_image(room_model):
    # A model keeps the frames of the images it did not register; the covariance needs every frame
    # posed ("Frame does not have a valid pose" before).
    model, _, _ = room_model
    partial = copy.deepcopy(model)
    partial.deregister_frame(partial.image(sorted(partial.reg_image_ids())[-1]).frame_id)
    moved = copy.deepcopy(partial)
    moved.camera(1).principal_point_x += 5.0
    assert mapping.principal_point_shifts_in_sigmas(partial, moved, [1], THREADS)[1] >= 3.0


def test_registration_bar_counts_distinct_registered_images(monkeypatch, tmp_path):
    """A real COLMAP run: the bar moves only forward to the number of distinct
    registered images and never past its total."""
    names = [f"room_{i:02d}.jpg" for i in range(3, 7)]
    db = tmp_path / "database.db"
    extract_and_match(db, ROOM / "images", names, num_threads=THREADS)
    bars = []

    class Bar(mapping.tqdm):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            self.seen = []
            bars.append(self)

        def update(self, n=1):
            super().update(n)
            self.seen.append(self.n)

    monkeypatch.setattr(mapping, "tqdm", Bar)
    models = mapping.colmap_mapping(db, mapping.pipeline_options(THREADS, 0, ROOM / "images"), show_progress=True)
    registered = {m.image(i).name for m in models for i in m.reg_image_ids()}
    (bar,) = bars
    assert bar.total == len(names) and bar.n == len(registered) > 0
    assert bar.seen == sorted(bar.seen) and max(bar.seen) <= bar.total


def test_points_beyond_the_bound_at_a_robust_optimum_are_deleted(room_model):
    model, _, _ = room_model
    clean, n = mapping.without_coherent_outliers(model, 4.0, THREADS)
    assert n == 0 and clean.num_points3D() == model.num_points3D() and clean is not model
    bad = copy.deepcopy(model)
    rng = np.random.default_rng(0)
    ids = sorted(bad.points3D)
    wrong = set(rng.choice(ids, len(ids) // 20, replace=False).tolist())  # 5 % of the points
    for pid in wrong:
        for el in bad.point3D(pid).track.elements:
            p2 = bad.image(el.image_id).points2D[el.point2D_idx]
            p2.xy = p2.xy + rng.uniform(6.0, 10.0) * np.array([np.cos(a := rng.uniform(0, 2 * np.pi)), np.sin(a)])
    bad.update_point_3d_errors()
    kept, n = mapping.without_coherent_outliers(bad, 4.0, THREADS)
    deleted = set(bad.points3D) - set(kept.points3D)
    assert n == len(deleted)
    assert len(deleted & wrong) >= 0.7 * len(wrong) and len(deleted - wrong) <= 0.005 * len(ids)  # 83 of 101, 0
    assert bad.num_points3D() == len(ids)  # the input is not changed


def test_a_coherent_minority_of_wrong_tracks_does_not_pull_the_focal(room_model):
    model, cache, po = room_model
    _, n = mapping.without_coherent_outliers(model, 4.0, THREADS)
    assert not mapping.has_coherent_outliers(n, model.num_points3D())  # clean: least squares alone
    bad = with_coherent_wrong_tracks(model, 0.25, (1.02, 1.12))
    kept, n = mapping.without_coherent_outliers(bad, 4.0, THREADS)
    assert mapping.has_coherent_outliers(n, bad.num_points3D())  # 69 of 2 028 beyond the bound
    least_squares, _ = mapping.refine_with_guard(kept, cache, po)
    refined, held = mapping.refine_with_guard(kept, cache, po, robust=True)
    f_ls, f_robust = least_squares.camera(1).params[0], refined.camera(1).params[0]
    assert held == {}
    assert abs(f_ls / 300.0 - 1.0) > 0.003  # measured 301.5
    assert abs(f_robust / 300.0 - 1.0) < 0.3 * abs(f_ls / 300.0 - 1.0)  # measured 300.1
