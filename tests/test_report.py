"""Metrics, ground-truth errors and the HTML report, on small synthetic models."""

import json
import re

import cv2
import numpy as np
import pycolmap
import pytest

from radialinit import report
from radialinit import final_model as fm


def _synthetic(seed=0, num_frames=5):
    pycolmap.set_random_seed(seed)
    opts = pycolmap.SyntheticDatasetOptions(num_rigs=1, num_frames_per_rig=num_frames, num_points3D=200,
                                            num_cameras_per_rig=1)
    opts.camera_model_id = pycolmap.CameraModelId.SIMPLE_DIVISION
    opts.camera_params = [300.0, 512.0, 384.0, -0.3]
    return pycolmap.synthesize_dataset(opts)


def _random_rotation(rng):
    q = rng.normal(size=4)
    return pycolmap.Rotation3d(q / np.linalg.norm(q)).matrix()


def test_reconstruction_stats_counts_and_errors():
    rec = _synthetic()
    s = report.reconstruction_stats(rec)
    assert s["num_registered_images"] == 5
    assert s["num_points3D"] == rec.num_points3D() > 100
    assert s["mean_track_length"] >= 2
    assert 0 <= s["mean_reprojection_error_px"] < 1e-6


def test_similarity_from_poses_recovers_a_known_transform():
    rng = np.random.default_rng(3)
    R_est = np.array([_random_rotation(rng) for _ in range(6)])
    c_est = rng.normal(size=(6, 3))
    s, R, t = 2.5, _random_rotation(rng), np.array([1.0, -2.0, 0.5])
    c_true = s * c_est @ R.T + t
    R_true = R_est @ R.T  # cam_from_world rotations in the true frame
    s2, R2, t2 = report.similarity_from_poses(R_est, c_est, R_true, c_true)
    assert s2 == pytest.approx(s, rel=1e-12)
    np.testing.assert_allclose(R2, R, atol=1e-12)
    np.testing.assert_allclose(t2, t, atol=1e-12)


def test_similarity_from_poses_collinear_centres_still_aligns_rotation():
    rng = np.random.default_rng(4)
    R_est = np.array([_random_rotation(rng) for _ in range(5)])
    c_est = np.outer(np.arange(5.0), [1.0, 0.0, 0.0])  # a straight line: centres leave a roll free
    R = _random_rotation(rng)
    _, R2, _ = report.similarity_from_poses(R_est, c_est, R_est @ R.T, c_est @ R.T)
    np.testing.assert_allclose(R2, R, atol=1e-12)


def test_similarity_from_poses_refuses_bad_input():
    with pytest.raises(ValueError, match="matching rotations"):
        report.similarity_from_poses(np.eye(3)[None], np.zeros((1, 3)), np.eye(3)[None], np.zeros((1, 3)))


def test_pose_errors_zero_after_similarity_and_sees_a_perturbed_rotation():
    gt = _synthetic()
    est = pycolmap.Reconstruction(gt)
    est.transform(pycolmap.Sim3d(0.3, pycolmap.Rotation3d(np.array([0.1, -0.2, 0.3])), np.array([1.0, 2.0, 3.0])))
    e = report.pose_errors(est, gt)
    assert e["num_compared"] == 5
    assert e["rotation_error_deg_max"] < 1e-6
    assert e["centre_error_rel_max"] < 1e-9
    # Rotate one camera by 2 degrees about its optical axis.
    image_id = sorted(est.reg_image_ids())[2]
    frame = est.frame(est.image(image_id).frame_id)
    pose = frame.rig_from_world
    frame.rig_from_world = pycolmap.Rigid3d(
        pycolmap.Rotation3d(np.array([0.0, 0.0, np.radians(2.0)])) * pose.rotation, pose.translation
    )
    e = report.pose_errors(est, gt)
    assert e["rotation_error_deg_max"] == pytest.approx(2.0, abs=0.5)
    assert e["rotation_error_deg_median"] < 0.5


def test_ray_angle_zero_for_same_camera_and_grows_with_focal_error():
    cam = pycolmap.Camera(model="SIMPLE_DIVISION", width=640, height=480, params=[300.0, 320.0, 240.0, -0.36])
    grid = report.image_circle_grid(640, 480, 16.0)
    assert np.all(np.hypot(grid[:, 0] - 320, grid[:, 1] - 240) <= 240)
    assert report.ray_angle_errors_deg(cam, cam, grid).max() < 1e-6
    errs = []
    for scale in (1.02, 1.05, 1.10):
        other = pycolmap.Camera(model="SIMPLE_DIVISION", width=640, height=480,
                                params=[300.0 * scale, 320.0, 240.0, -0.36])
        errs.append(report.ray_angle_errors_deg(other, cam, grid).mean())
    assert 0 < errs[0] < errs[1] < errs[2]


def test_ray_angle_division_fit_of_equidistant_matches_the_documented_floor():
    # example_data/README.md: best SIMPLE_DIVISION fit f 294.56, k -0.3834 of the equidistant camera
    # (f 290), 0.134 deg mean over the whole image. Inside the image circle it must be smaller.
    true = pycolmap.Camera(model="OPENCV_FISHEYE", width=640, height=480,
                           params=[290.0, 290.0, 320.0, 240.0, 0.0, 0.0, 0.0, 0.0])
    fit = pycolmap.Camera(model="SIMPLE_DIVISION", width=640, height=480, params=[294.56, 320.0, 240.0, -0.3834])
    circle = report.ray_angle_errors_deg(fit, true, report.image_circle_grid(640, 480, 8.0)).mean()
    xs, ys = np.meshgrid(np.arange(4, 640, 8.0), np.arange(4, 480, 8.0))
    whole = report.ray_angle_errors_deg(fit, true, np.column_stack([xs.ravel(), ys.ravel()])).mean()
    assert whole == pytest.approx(0.134, abs=0.02)
    assert circle < whole


def test_rays_of_a_kannala_brandt_camera_go_beyond_90_degrees():
    # COLMAP's cam_ray_from_img folds these rays back; a 200 deg lens has pixels up to 100 deg (the real
    # boofcv set's rim band measured 1.07 deg of ray error folded, 0.20 deg unfolded).
    cam = pycolmap.Camera(model="OPENCV_FISHEYE", width=640, height=720,
                          params=[190.0, 190.0, 320.0, 360.0, -0.02, 0.01, 0.0, 0.0])
    theta = np.radians([30.0, 85.0, 95.0, 100.0])
    r = 190.0 * theta * (1 - 0.02 * theta ** 2 + 0.01 * theta ** 4)
    rays = fm.model_rays(cam, np.column_stack([320.0 + r, np.full_like(r, 360.0)]))
    np.testing.assert_allclose(np.degrees(np.arccos(rays[:, 2])), [30.0, 85.0, 95.0, 100.0], atol=1e-6)
    assert np.all(rays[:, 1] == pytest.approx(0.0, abs=1e-12)) and np.all(rays[:, 0] > 0)
    assert report.ray_angle_errors_deg(cam, cam, np.array([[320.0 + r[-1], 360.0]]))[0] < 1e-6


def test_ground_truth_errors_of_the_truth_itself():
    gt = _synthetic()
    e = report.ground_truth_errors(pycolmap.Reconstruction(gt), gt)
    assert e["registered_fraction"] == 1.0
    assert e["rotation_error_deg_max"] < 1e-6
    assert e["ray_angle_error_deg_max"] < 1e-6


def test_undistorted_preview_of_a_pinhole_image_is_the_image():
    rng = np.random.default_rng(0)
    img = cv2.GaussianBlur((rng.random((120, 160)) * 255).astype(np.uint8), (0, 0), 2.0)
    fp = 80.0 / np.tan(np.radians(100.0) / 2)  # the preview's own pinhole
    cam = pycolmap.Camera(model="SIMPLE_PINHOLE", width=160, height=120, params=[fp, 80.0, 60.0])
    out = report.undistorted_preview(img, cam)
    assert out.shape == img.shape
    diff = np.abs(out[2:-2, 2:-2].astype(float) - img[2:-2, 2:-2])
    assert diff.max() <= 1.0


def _two_methods(tmp_path, num_frames=5):
    """The truth as "radial" (with λ votes) and a copy with a worse focal as "colmap", and their images."""
    gt = _synthetic(num_frames=num_frames)
    image_dir = tmp_path / "images"
    image_dir.mkdir()
    rng = np.random.default_rng(0)
    for im in gt.images.values():
        cv2.imwrite(str(image_dir / im.name), cv2.GaussianBlur((rng.random((768, 1024)) * 255).astype(np.uint8),
                                                               (0, 0), 3.0))
    worse = pycolmap.Reconstruction(gt)
    for cam in worse.cameras.values():
        cam.params = [cam.params[0] * 1.1, *cam.params[1:]]
    grid = np.linspace(-1, 1, 50)
    votes = {1: {"lambda": grid.tolist(), "cost": (40 * np.abs(grid + 0.3)).tolist(), "chosen": -0.3, "num_pairs": 7}}
    methods = {}
    for name, rec, v in (("radial", gt, votes), ("colmap", worse, None)):
        summary = {"num_images": num_frames, **report.reconstruction_stats(rec), "runtime_s": 1.0,
                   "cameras": [{**report.camera_dict(c), "num_images": num_frames} for c in rec.cameras.values()],
                   "init": {"method": name, "fallback": None}}
        methods[name] = ([rec], summary, v)
    return gt, image_dir, methods


def test_camera_dict_names_the_parameters():
    cam = pycolmap.Camera(model="SIMPLE_DIVISION", width=640, height=480, params=[300.0, 320.0, 240.0, -0.36])
    d = report.camera_dict(cam)
    assert d["params"] == {"f": 300.0, "cx": 320.0, "cy": 240.0, "k": pytest.approx(-0.36)}
    cam = pycolmap.Camera(model="OPENCV_FISHEYE", width=640, height=480, params=[1, 2, 3, 4, 5, 6, 7, 8])
    assert list(report.camera_dict(cam)["params"]) == ["fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"]


def test_verdict_names_the_best_method_and_its_margin():
    assert report.verdict({"radial": 0.16, "colmap": 1.0, "colmap-division": 0.5}, "low", "{:.3f}", "°") == \
        (["radial"], "radial best by 0.340° (lower is better)")
    assert report.verdict({"radial": 12, "colmap": 10}, "high", "{:d}", " images") == \
        (["radial"], "radial best by 2 images (higher is better)")
    assert report.verdict({"radial": 12, "colmap": 12, "x": 3}, "high", "{:d}")[0] == ["radial", "colmap"]
    assert report.verdict({"radial": 1.0, "colmap": None, "x": float("nan")}, "low", "{:.3f}") == ([], "")


def test_write_report_is_self_contained(tmp_path):
    gt, image_dir, methods = _two_methods(tmp_path)
    gt_dir = tmp_path / "gt"
    gt_dir.mkdir()
    gt.write_text(str(gt_dir))
    rep = report.write_report(tmp_path, image_dir, methods, gt, ground_truth_path=gt_dir)
    data = json.loads((tmp_path / "report.json").read_text())
    assert data["methods"]["radial"]["rotation_error_deg_max"] < 1e-6
    assert rep["methods"]["radial"]["num_registered_images"] == 5
    assert data["ground_truth"] == str(gt_dir)
    assert data["verdicts"]["ray_angle_error_deg_mean"]["best"] == ["radial"]
    page = (tmp_path / "report.html").read_text()
    assert page.count("data:image/png;base64,") == 4  # λ votes, preview, camera centres, radial profiles
    assert "Radial profiles" in page
    assert "http" not in page  # nothing fetched from outside
    assert "Reconstruction(" not in page and str(gt_dir) in page
    assert re.search(r"radial best by \d+\.\d+° \(lower is better\)", page)
    assert "<td class=best>" in page
    # A Reconstruction without a path is named as such, never by its repr.
    report.write_report(tmp_path, image_dir, methods, gt)
    page = (tmp_path / "report.html").read_text()
    assert "Reconstruction(" not in page and "given as a pycolmap.Reconstruction" in page


def test_report_without_ground_truth_shows_what_separates_the_methods(tmp_path):
    _, image_dir, methods = _two_methods(tmp_path)
    report.write_report(tmp_path, image_dir, methods)
    page = (tmp_path / "report.html").read_text()
    for text in ("mean reprojection error", "mean track length", "Estimated cameras", "f = 330", "k = -0.3",
                 "camera consistency across images", "1 camera for 5 images", "Undistorted preview of"):
        assert text in page, text
    assert page.count("data:image/png;base64,") == 2  # λ votes, preview
    assert "ground truth: none" in page


def test_camera_consistency_gives_the_spread_of_f():
    cams = [{"camera_id": i, "model": "SIMPLE_DIVISION", "width": 640, "height": 480, "num_images": 1,
             "params": {"f": f, "cx": 320.0, "cy": 240.0, "k": -0.3}} for i, f in ((1, 300.0), (2, 303.0), (3, 306.0))]
    text = report._camera_consistency({"cameras": cams})
    assert "3 cameras (camera 1: 1 images" in text and "spread 2.0% over 3 cameras" in text


def test_lambda_plot_draws_the_lambda_used_and_the_refined_one(monkeypatch):
    lines = []
    import matplotlib.axes

    real = matplotlib.axes.Axes.axvline
    monkeypatch.setattr(matplotlib.axes.Axes, "axvline",
                        lambda self, x, **kw: lines.append((x, kw.get("label"))) or real(self, x, **kw))
    grid = np.linspace(-1, 1, 21)
    votes = {1: {"lambda": grid.tolist(), "cost": (10 * np.abs(grid + 0.6)).tolist(), "chosen": -0.45, "num_pairs": 3}}
    assert report._lambda_votes_plot(votes, {1: -0.47})
    assert lines == [(-0.45, "camera 1: λ used by the start = -0.450"),
                     (-0.47, "camera 1: λ after refinement = -0.470")]


def test_radial_profile_of_the_upgraded_and_the_division_models():
    kb = pycolmap.Camera(model="OPENCV_FISHEYE", width=640, height=480, params=[200, 200, 320, 240, 0, 0, 0, 0])
    r, theta = report.radial_profile(kb)
    assert np.allclose(theta, np.degrees(r / 200.0), atol=1e-6)  # equidistant, beyond 90° too
    assert theta.max() > 110.0
    div = pycolmap.Camera(model="SIMPLE_DIVISION", width=640, height=480, params=[300.0, 320.0, 240.0, -0.36])
    r, theta = report.radial_profile(div)
    x = r / 300.0
    assert np.allclose(theta, np.degrees(np.arctan2(x, 1 - 0.36 * x * x)), atol=1e-6)
    # A model COLMAP evaluates only to 90°: the profile stops where it no longer projects back.
    tan = pycolmap.Camera(model="RAD_TAN_THIN_PRISM_FISHEYE", width=640, height=480,
                          params=[200, 200, 320, 240] + [0] * 12)
    r, theta = report.radial_profile(tan)
    assert theta.max() < 90.0 and r.max() > 250.0


def test_init_text_says_which_pairs_were_passed_over():
    pair = {"pair": ["b.jpg", "c.jpg"], "num_inliers": 271, "tri_angle_deg": 11.3}
    grown = report._init_text({"initial_pair": pair, "initial_pairs_passed_over": []})
    assert "Initial pair b.jpg / c.jpg: 271 inliers" in grown and "passed over" not in grown
    passed = report._init_text({"initial_pair": pair, "initial_pairs_passed_over": [{"pair": ["a.jpg", "b.jpg"]}] * 6})
    assert "6 pairs with more inliers or parallax passed over" in passed
