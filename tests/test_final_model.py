"""The final camera model: the ray fit (beyond 90° too), the held-out choice
of ``auto`` on a division and on a fisheye scene, the guard, bad names."""

import copy
import shutil
from pathlib import Path

import numpy as np
import pycolmap
import pytest

from radialinit import final_model as fm
from radialinit import mapping, pipeline, report
from radialinit.cli import _options, build_parser
from radialinit.database import extract_and_match, quiet_colmap, reverify_pairs, write_cameras
from radialinit.pipeline import ReconstructOptions
from radialinit.start import choose_initial_pair, seed_reconstruction
from wrong_tracks import with_coherent_wrong_tracks

EXAMPLE = Path(__file__).resolve().parents[1] / "example_data"
ROOM = EXAMPLE / "room_division"
COURTYARD = EXAMPLE / "courtyard_equidistant"
THREADS = 2

quiet_colmap()


def _division(f, k, width=640, height=480):
    cam = pycolmap.Camera(model="SIMPLE_DIVISION", width=width, height=height, params=[f, width / 2, height / 2, k])
    cam.camera_id = 1
    return cam


def _mapped(tmp_path_factory, scene, names, cam):
    """``names`` of ``scene`` mapped with the division camera ``cam`` held;
    returns (model, cache, options with the intrinsics freed)."""
    db = tmp_path_factory.mktemp(f"final_{scene.name}") / "database.db"
    extract_and_match(db, scene / "images", names, num_threads=THREADS)
    write_cameras(db, [cam])
    reverify_pairs(db, THREADS, compute_relative_pose=True)
    po = mapping.pipeline_options(THREADS, 0, scene / "images", [cam], refine_intrinsics=False)
    cache, manager = seed_reconstruction(db, choose_initial_pair(db), po)
    (model,) = mapping.continue_mapping(cache, manager, po)
    return model, cache, mapping.pipeline_options(THREADS, 0, scene / "images", [cam], refine_intrinsics=True)


@pytest.fixture(scope="module")
def room_model(tmp_path_factory):
    return _mapped(tmp_path_factory, ROOM, [f"room_{i:02d}.jpg" for i in range(2, 8)], _division(300.0, -0.36))


@pytest.fixture(scope="module")
def courtyard_model(tmp_path_factory):
    # The equidistant lens's best division fit (example_data/README.md): 0.134° of ray error at best.
    return _mapped(tmp_path_factory, COURTYARD, [f"courtyard_{i:02d}.jpg" for i in range(1, 10)],
                   _division(294.561, -0.38342))


# ---------------------------------------------------------------- names


def test_an_unknown_model_name_lists_the_available_ones():
    with pytest.raises(ValueError, match="must be one of SIMPLE_DIVISION, DIVISION, .*OPENCV_FISHEYE.*, auto, got"):
        fm.check_final_model("KANNALA_BRANDT")
    with pytest.raises(ValueError, match="RAD_TAN_THIN_PRISM_FISHEYE"):
        ReconstructOptions(final_model="opencv_fisheye").check()
    for name in fm.FINAL_MODELS[:-1]:
        assert name in pycolmap.CameraModelId.__members__
    args = build_parser().parse_args(["reconstruct", "in", "out", "--final-model", "auto"])
    assert _options(args).final_model == "auto" and ReconstructOptions().final_model == "SIMPLE_DIVISION"


# ------------------------------------------------------------- ray fit


@pytest.mark.parametrize("model, params", [("SIMPLE_DIVISION", [300.0, 330.0, 250.0, -1.2]),
                                           ("DIVISION", [300.0, 310.0, 330.0, 250.0, -1.2])])
def test_the_rays_of_a_division_camera_are_its_closed_form_beyond_90_degrees(model, params):
    """model_rays lifts (x, y, 1 + λ r²) with the camera's own focal lengths and
    principal point; inside 90° that is COLMAP's unprojection, beyond it COLMAP
    folds the ray back (z > 0) where the closed form goes on (z < 0)."""
    cam = pycolmap.Camera.create_from_model_name(1, model, 300.0, 660, 500)
    cam.params = params
    r = np.linspace(0.0, 320.0, 33)
    px = np.column_stack([330.0 + r * 0.8, 250.0 + r * 0.6])
    rays = fm.model_rays(cam, px)
    fx, fy = (params[0], params[0]) if model == "SIMPLE_DIVISION" else params[:2]
    x, y = (px[:, 0] - 330.0) / fx, (px[:, 1] - 250.0) / fy
    expected = np.column_stack([x, y, 1.0 + params[-1] * (x * x + y * y)])
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    assert np.allclose(rays, expected, atol=1e-12)
    inside = expected[:, 2] > 0.05
    assert 4 < np.sum(~inside) and 10 < np.sum(inside)
    colmap = np.asarray(cam.cam_ray_from_img(px[inside]), dtype=float)
    assert np.allclose(rays[inside], colmap / np.linalg.norm(colmap, axis=1, keepdims=True), atol=1e-9)


def test_the_ray_fit_reaches_beyond_90_degrees():
    # A 195° lens: the division camera's rays reach 97° at the image circle.
    src = _division(200.0, -0.5, 640, 640)
    px = fm.disc_pixels(src, {"center": [320.0, 320.0], "radius": 310.0})
    theta = np.degrees(np.arccos(fm.division_rays(src, px)[:, 2]))
    assert theta.max() > 95.0
    cam, fit = fm.fit_model(src, "OPENCV_FISHEYE", px)
    assert cam.model.name == "OPENCV_FISHEYE" and fit["max_theta_deg"] == pytest.approx(theta.max())
    angles = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", fm.model_rays(cam, px), fm.division_rays(src, px)),
                                          -1, 1)))
    beyond = theta > 90.0
    assert beyond.sum() > 500
    assert angles[beyond].mean() < 0.03 and angles.max() < 0.1
    # The identity behind it: pycolmap's own projection of the fitted camera agrees below 90°.
    below = theta < 80.0
    back = np.asarray(cam.img_from_cam(fm.model_rays(cam, px[below])), dtype=float)
    assert np.abs(back - px[below]).max() < 1e-6
    # Without the identity COLMAP's model stops at 90°: a simpler model is fitted only there.
    _, fit_fisheye = fm.fit_model(src, "FISHEYE", px)
    _, fit_tan = fm.fit_model(src, "RAD_TAN_THIN_PRISM_FISHEYE", px)
    assert fit_fisheye["max_theta_deg"] > 95.0 and fit_tan["max_theta_deg"] <= fm.MAX_COLMAP_THETA_DEG


def test_the_ray_fit_of_an_equidistant_lens_is_exact_where_division_is_not():
    true = pycolmap.Camera(model="OPENCV_FISHEYE", width=640, height=480, params=[290, 290, 320, 240, 0, 0, 0, 0])
    div = _division(294.561, -0.38342)
    px = fm.disc_pixels(div)
    simple, _ = fm.fit_model(div, "SIMPLE_FISHEYE", px)
    assert simple.params[0] == pytest.approx(290.0, rel=0.005)  # r = f θ: the division fit's rays, in f θ
    assert np.mean(report.ray_angle_errors_deg(div, true, px)) == pytest.approx(0.134, abs=0.01)


# ----------------------------------------------------------------- auto


def test_auto_keeps_the_division_camera_of_a_division_lens(room_model):
    model, cache, po = room_model
    before = copy.deepcopy(model)
    final, info = fm.upgrade_model(model, cache, po, "auto", seed=0)
    cam = info["cameras"]["1"]
    assert cam["model"] == "SIMPLE_DIVISION" and final.camera(1).model.name == "SIMPLE_DIVISION"
    assert set(cam["candidates"]) == set(fm.AUTO_CANDIDATES)
    assert info["num_held_out_points"] == round(fm.HELD_OUT_FRACTION * before.num_points3D())
    assert model.camera(1).params.tolist() == before.camera(1).params.tolist()  # the input is not changed
    assert report.ground_truth_errors(final, ROOM / "ground_truth")["ray_angle_error_deg_mean"] < 0.02


def test_auto_upgrades_the_camera_of_a_fisheye_lens(courtyard_model):
    model, cache, po = courtyard_model
    final, info = fm.upgrade_model(model, cache, po, "auto", seed=0)
    cam = info["cameras"]["1"]
    held = {m: c["held_out_error_px"] for m, c in cam["candidates"].items()}
    # The lens is equidistant: a Kannala-Brandt model, the one-focal one when it is as good.
    assert cam["model"] in ("SIMPLE_FISHEYE", "OPENCV_FISHEYE") and final.camera(1).model.name == cam["model"]
    assert held[cam["model"]] < 0.8 * held["SIMPLE_DIVISION"]
    before = report.ground_truth_errors(model, COURTYARD / "ground_truth")
    after = report.ground_truth_errors(final, COURTYARD / "ground_truth")
    assert before["ray_angle_error_deg_mean"] > 0.1
    assert after["ray_angle_error_deg_mean"] < 0.5 * before["ray_angle_error_deg_mean"]
    assert after["rotation_error_deg_median"] < 0.5 * before["rotation_error_deg_median"]
    assert final.num_reg_images() == model.num_reg_images()
    # Re-triangulated with the new camera; the robust end deletes a few points beyond 4 sigmas.
    deleted = info["num_points_deleted_at_the_robust_end"]
    assert info["robust_end"] and 0 < deleted < 0.1 * model.num_points3D()
    assert final.num_points3D() + deleted >= 0.95 * model.num_points3D()
    # The true principal point is where the division camera has it: the data does not move it.
    assert cam["principal_point_refined"] is False and cam["principal_point_evidence"]["shift_sigmas"] < 3.0


def _off_centre(model, shift=(4.0, -3.0)):
    """``model`` with its division camera's principal point moved by ``shift`` px (the true one is (320, 240))."""
    moved = copy.deepcopy(model)
    cam = moved.camera(1)
    cam.principal_point_x, cam.principal_point_y = 320.0 + shift[0], 240.0 + shift[1]
    return moved, {1: {"center": (cam.principal_point_x, cam.principal_point_y), "radius": 400.0}}


def test_the_upgrade_frees_an_image_circles_principal_point_where_the_data_determines_it(courtyard_model):
    # A real image circle's centre need not be the optical axis (the 200 deg set: 1.45 px apart). Here the
    # circle says 5 px off; nine courtyard images put the principal point 0.75 px from the truth (1.1 sigmas
    # from 1.5 px off, so a smaller shift would rightly be held).
    model, cache, po = courtyard_model
    moved, circles = _off_centre(model)
    final, info = fm.upgrade_model(moved, cache, po, "auto", circles, seed=0)
    cam = info["cameras"]["1"]
    assert cam["model"] != "SIMPLE_DIVISION" and cam["principal_point_refined"] is True
    assert cam["principal_point_evidence"]["shift_sigmas"] >= 3.0
    cx, cy = final.camera(1).principal_point_x, final.camera(1).principal_point_y
    assert np.hypot(cx - 320.0, cy - 240.0) < 1.0  # from 5 px off
    held, held_info = fm.upgrade_model(moved, cache, po, "auto", circles, refine_principal_point=False, seed=0)
    assert held_info["cameras"]["1"]["principal_point_refined"] is False
    assert (held.camera(1).principal_point_x, held.camera(1).principal_point_y) == (324.0, 237.0)
    ray = {k: report.ground_truth_errors(r, COURTYARD / "ground_truth")["ray_angle_error_deg_mean"]
           for k, r in (("freed", final), ("held", held))}
    assert ray["freed"] < 0.5 * ray["held"]


def test_an_image_the_division_camera_left_out_is_registered_with_the_upgraded_one(courtyard_model):
    model, cache, po = courtyard_model
    partial = copy.deepcopy(model)
    left_out = sorted(partial.reg_image_ids())[-1]
    partial.deregister_frame(partial.image(left_out).frame_id)
    assert not partial.image(left_out).has_pose
    final, info = fm.upgrade_model(partial, cache, po, "auto", seed=0)
    assert info["cameras"]["1"]["model"] != "SIMPLE_DIVISION"
    assert final.num_reg_images() == model.num_reg_images() and final.image(left_out).has_pose
    assert info["num_images_registered_after_the_upgrade"] == 1
    assert final.image(left_out).num_points3D > 100  # triangulated, not only posed
    errors = report.ground_truth_errors(final, COURTYARD / "ground_truth")
    assert errors["rotation_error_deg_median"] < 0.2 and errors["ray_angle_error_deg_mean"] < 0.05


def test_the_robust_end_keeps_a_coherent_minority_of_wrong_tracks_from_pulling_the_focal(courtyard_model):
    model, cache, po = courtyard_model
    clean, _ = fm.upgrade_model(model, cache, po, "SIMPLE_FISHEYE", seed=0)
    bad = with_coherent_wrong_tracks(model, 0.25, (1.02, 1.12))
    final, info = fm.upgrade_model(bad, cache, po, "SIMPLE_FISHEYE", seed=0)
    assert info["cameras"]["1"]["model"] == "SIMPLE_FISHEYE" and info["num_points_deleted_at_the_robust_end"] > 0
    plain, plain_info = fm.upgrade_model(bad, cache, po, "SIMPLE_FISHEYE", seed=0, robust=False)  # never
    assert not plain_info["robust_end"] and plain_info["num_points_deleted_at_the_robust_end"] == 0
    f_clean, f_robust, f_plain = (r.camera(1).params[0] for r in (clean, final, plain))
    # Measured: clean 289.83, robust 289.88, plain 290.42 (the wrong tracks pull it long).
    assert f_plain - f_clean > 0.3
    assert abs(f_robust - f_clean) < 0.3 * (f_plain - f_clean)


# ---------------------------------------------------------------- guard


def test_an_upgrade_that_overfits_is_refused(room_model):
    model, cache, po = room_model
    few = copy.deepcopy(model)
    for pid in sorted(few.point3D_ids())[40:]:
        few.delete_point3D(pid)
    final, info = fm.upgrade_model(few, cache, po, "RAD_TAN_THIN_PRISM_FISHEYE", seed=0)
    cam = info["cameras"]["1"]
    assert cam["model"] == "SIMPLE_DIVISION" and final.camera(1).model.name == "SIMPLE_DIVISION"
    assert cam["reason"].startswith("RAD_TAN_THIN_PRISM_FISHEYE refused")


def test_the_guard_refuses_a_drifting_camera_and_no_improvement():
    entry = {"held_out_error_px": 0.30, "drift": None}
    base = {"held_out_error_px": 0.31, "drift": None}
    assert fm._choose({"SIMPLE_DIVISION": base, "OPENCV_FISHEYE": entry}, "OPENCV_FISHEYE")[0] == "OPENCV_FISHEYE"
    model, why = fm._choose({"SIMPLE_DIVISION": base, "OPENCV_FISHEYE": {**entry, "drift": "focal 300 -> 400 px"}},
                            "OPENCV_FISHEYE")
    assert model == "SIMPLE_DIVISION" and "drifted (focal 300 -> 400 px)" in why
    model, why = fm._choose({"SIMPLE_DIVISION": base, "OPENCV_FISHEYE": {**entry, "held_out_error_px": 0.32}},
                            "OPENCV_FISHEYE")
    assert model == "SIMPLE_DIVISION" and "not below" in why
    # auto: the fewest parameters within the margin of the lowest error; a drifting model is out.
    close = {"SIMPLE_FISHEYE": {**entry, "held_out_error_px": 0.6}, "SIMPLE_DIVISION": base,
             "DIVISION": {**entry, "held_out_error_px": 0.305}, "OPENCV_FISHEYE": {**entry, "held_out_error_px": 0.304}}
    assert fm._choose(close, "auto")[0] == "SIMPLE_DIVISION"
    close["OPENCV_FISHEYE"]["held_out_error_px"] = 0.2
    assert fm._choose(close, "auto")[0] == "OPENCV_FISHEYE"
    close["OPENCV_FISHEYE"]["drift"] = "principal point moved 40.0 px"
    model, why = fm._choose(close, "auto")
    assert model == "SIMPLE_DIVISION" and "drifted: principal point" in why
    a = pycolmap.Camera(model="SIMPLE_DIVISION", width=640, height=480, params=[300.0, 320.0, 240.0, -0.36])
    b = pycolmap.Camera(model="OPENCV_FISHEYE", width=640, height=480, params=[300, 300, 360, 240, 0, 0, 0, 0])
    assert "principal point moved 40.0 px" == fm.camera_drift(a, b, check_lambda=False)
    b.params = [300, 300, 320, 240, float("nan"), 0, 0, 0]
    assert fm.camera_drift(a, b, check_lambda=False) == "non-finite parameters"


# ------------------------------------------------------------- pipeline


def test_reconstruct_with_auto_writes_the_final_cameras_and_their_evidence(tmp_path):
    images = tmp_path / "images"
    images.mkdir()
    for i in (3, 4, 5):
        shutil.copyfile(COURTYARD / "images" / f"courtyard_{i:02d}.jpg", images / f"courtyard_{i:02d}.jpg")
    opts = ReconstructOptions(num_threads=THREADS, seed=0, show_progress=False, final_model="auto")
    summary = pipeline.reconstruct(images, tmp_path / "out", opts)
    (evidence,) = summary["init"]["final_model"]
    cam = evidence["cameras"]["1"]
    assert evidence["requested"] == "auto" and set(cam["candidates"]) == set(fm.AUTO_CANDIDATES)
    assert summary["cameras"][0]["model"] == cam["model"] != "SIMPLE_DIVISION"
    assert pycolmap.Reconstruction(str(tmp_path / "out" / "sparse" / "0")).camera(1).model.name == cam["model"]
    assert "final camera model (auto)" in summary["init"]["timings_s"]
