"""The COLMAP pipeline: each step on small data, then end to end on the
example scenes against ground truth (one ``compare`` run per scene, shared by
the assertions through module-scoped fixtures)."""

import json
import shutil
from pathlib import Path

import cv2
import numpy as np
import pycolmap
import pytest

from radialinit import colmap_init as ci
from radialinit import division, report

EXAMPLE = Path(__file__).resolve().parents[1] / "example_data"
ROOM = EXAMPLE / "room_division"
COURTYARD = EXAMPLE / "courtyard_equidistant"
THREADS = 2

ci.quiet_colmap()


def _gt(scene):
    return pycolmap.Reconstruction(str(scene / "ground_truth"))


def _gt_relative_pose(gt, name1, name2):
    a = gt.find_image_with_name(name1).cam_from_world()
    b = gt.find_image_with_name(name2).cam_from_world()
    return b * a.inverse()


def _angle_deg(u, v):
    u, v = np.asarray(u, float), np.asarray(v, float)
    return float(np.degrees(np.arccos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v), -1, 1))))


# ------------------------------------------------------------------ input


def _write_images(folder, sizes, seed=0):
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    for i, (w, h) in enumerate(sizes):
        cv2.imwrite(str(folder / f"im{i}.png"), (rng.random((h, w)) * 255).astype(np.uint8))


def test_list_images_sorted_relative_and_filtered(tmp_path):
    _write_images(tmp_path / "a", [(32, 24)] * 2)
    _write_images(tmp_path / "b", [(32, 24)])
    (tmp_path / "notes.txt").write_text("x")
    assert ci.list_images(tmp_path) == ["a/im0.png", "a/im1.png", "b/im0.png"]


@pytest.mark.parametrize("make, message", [
    (lambda p: None, "does not exist"),
    (lambda p: p.mkdir(), "no images"),
    (lambda p: p.write_text("x"), "is not a folder"),
])
def test_list_images_refuses_missing_or_empty(tmp_path, make, message):
    target = tmp_path / "images"
    make(target)
    with pytest.raises(ci.ReconstructionError, match=message):
        ci.list_images(target)


def test_check_images_refuses_corrupt_and_mixed_sizes(tmp_path):
    _write_images(tmp_path, [(32, 24), (32, 24)])
    assert ci.check_images(tmp_path, ci.list_images(tmp_path), "single") == {"im0.png": (32, 24), "im1.png": (32, 24)}
    (tmp_path / "im2.jpg").write_bytes(b"\xff\xd8 not really a jpeg")
    with pytest.raises(ci.ReconstructionError, match="cannot read image .*im2.jpg"):
        ci.check_images(tmp_path, ci.list_images(tmp_path), "single")
    (tmp_path / "im2.jpg").unlink()
    _write_images(tmp_path / "sub", [(40, 30)])
    names = ci.list_images(tmp_path)
    with pytest.raises(ci.ReconstructionError, match="different sizes"):
        ci.check_images(tmp_path, names, "single")
    assert len(ci.check_images(tmp_path, names, "per-folder")) == 3
    assert len(ci.check_images(tmp_path, names, "per-image")) == 3


def test_check_images_needs_two(tmp_path):
    _write_images(tmp_path, [(32, 24)])
    with pytest.raises(ci.ReconstructionError, match="at least two images"):
        ci.check_images(tmp_path, ci.list_images(tmp_path), "single")


@pytest.mark.parametrize("field, value, message", [
    ("init", "bogus", "init must be one of"),
    ("camera_mode", "per-rig", "camera_mode must be one of"),
    ("focal_prior", -3.0, "focal_prior"),
    ("num_threads", 0, "num_threads"),
    ("seed", -1, "seed"),
    ("threshold_px", 0.0, "threshold_px"),
    ("max_pair_candidates", 0, "max_pair_candidates"),
])
def test_options_check_names_the_field(field, value, message):
    with pytest.raises(ValueError, match=message):
        ci.ReconstructOptions(**{field: value}).check()


# ---------------------------------------------------------- small helpers


def test_grid_coverage():
    assert ci.grid_coverage(np.empty((0, 2)), 100, 100) == 0.0
    assert ci.grid_coverage([[5, 5]], 100, 100, cells=4) == 1 / 16
    xs, ys = np.meshgrid(np.arange(12.5, 100, 25), np.arange(12.5, 100, 25))
    assert ci.grid_coverage(np.column_stack([xs.ravel(), ys.ravel()]), 100, 100, cells=4) == 1.0


def test_ray_depths_and_triangulation_angles():
    rng = np.random.default_rng(1)
    X = rng.uniform([-2, -2, 4], [2, 2, 8], size=(50, 3))
    R = pycolmap.Rotation3d(np.array([0.0, 0.2, 0.0])).matrix()
    t = np.array([-1.0, 0.0, 0.1])
    X2 = X @ R.T + t
    r1 = X / np.linalg.norm(X, axis=1, keepdims=True)
    r2 = X2 / np.linalg.norm(X2, axis=1, keepdims=True)
    d = ci.ray_depths(r1, r2, R, t)
    np.testing.assert_allclose(d[:, 0], np.linalg.norm(X, axis=1), rtol=1e-9)
    np.testing.assert_allclose(d[:, 1], np.linalg.norm(X2, axis=1), rtol=1e-9)
    c2 = -R.T @ t
    expected = [_angle_deg(x, x - c2) for x in X]
    np.testing.assert_allclose(ci.triangulation_angles_deg(r1, r2, R, t), expected, atol=1e-9)


def test_calibrated_rays_match_pycolmap_division_camera():
    cam = division.camera_from_lambda(-0.4096, 300.0, 640, 480)
    x = np.array([[10.5, 20.5], [320.0, 240.0], [600.0, 400.0]])
    lam, norm = division.lambda_from_camera(cam)
    ours = ci.calibrated_rays(x, 300.0, lam, norm)
    theirs = np.asarray(cam.cam_ray_from_img(x))
    theirs /= np.linalg.norm(theirs, axis=1, keepdims=True)
    np.testing.assert_allclose(ours, theirs, atol=1e-12)


def test_staged_output_publishes_on_success_and_marks_failure(tmp_path):
    out = tmp_path / "out"
    with ci.staged_output(out) as stage:
        assert (out / ci.INCOMPLETE_MARKER).exists()
        (stage / "summary.json").write_text("{}")
        (stage / "sparse").mkdir()
    assert (out / "summary.json").exists() and (out / "sparse").is_dir()
    assert not (out / ci.INCOMPLETE_MARKER).exists() and not (out / ci.STAGING_DIR).exists()
    with pytest.raises(RuntimeError):
        with ci.staged_output(out) as stage:
            (stage / "summary.json").write_text('{"new": 1}')
            raise RuntimeError("boom")
    assert (out / ci.INCOMPLETE_MARKER).exists()
    assert json.loads((out / "summary.json").read_text()) == {}  # the old result is not half-replaced
    with ci.staged_output(out) as stage:  # a rerun restarts cleanly
        (stage / "summary.json").write_text('{"again": 1}')
    assert json.loads((out / "summary.json").read_text()) == {"again": 1}
    assert not (out / ci.INCOMPLETE_MARKER).exists()


# ------------------------------------------------- steps on a small database


ROOM_SUBSET = ["room_03.jpg", "room_04.jpg", "room_05.jpg", "room_06.jpg"]


@pytest.fixture(scope="module")
def room_db(tmp_path_factory):
    """Features and matches of four room images (exact division model)."""
    db = tmp_path_factory.mktemp("room") / "database.db"
    ci.extract_and_match(db, ROOM / "images", ROOM_SUBSET, num_threads=THREADS)
    return db


def _copy(db, tmp_path):
    dst = tmp_path / "database.db"
    shutil.copyfile(db, dst)
    return dst


def test_extract_and_match_writes_division_cameras(room_db):
    with pycolmap.Database.open(room_db) as db:
        cams = db.read_all_cameras()
        assert db.num_images() == 4
        assert db.num_verified_image_pairs() >= 5
    assert len(cams) == 1
    assert cams[0].model.name == "SIMPLE_DIVISION" and cams[0].params[-1] == 0.0
    assert not cams[0].has_prior_focal_length


def test_initial_pair_candidates_ranked(room_db):
    cands = ci.initial_pair_candidates(room_db, max_candidates=3, min_num_verified=50)
    assert 1 <= len(cands) <= 3
    assert all(c.image_id1 < c.image_id2 for c in cands)
    assert [c.score for c in cands] == sorted((c.score for c in cands), reverse=True)
    assert all(0 < c.coverage <= 1 and c.num_verified <= c.num_matches for c in cands)


@pytest.fixture(scope="module")
def room_pair(room_db):
    return ci.estimate_pair(room_db, 1, 4, seed=0)


def test_estimate_pair_recovers_lambda_focal_and_pose(room_db, room_pair):
    est = room_pair
    assert est is not None and est.model == "f_l" and est.focal_source == "fundamental"
    assert est.lambda1_n == est.lambda2_n == pytest.approx(-0.4096, abs=0.03)
    assert est.focal1 == pytest.approx(300.0, rel=0.05)
    assert est.num_inliers > 0.5 * est.num_matches
    rel = _gt_relative_pose(_gt(ROOM), *est.image_names)
    assert _angle_deg(est.t, rel.translation) < 3.0
    R_err = est.R @ rel.rotation.matrix().T
    assert np.degrees(np.arccos(np.clip((np.trace(R_err) - 1) / 2, -1, 1))) < 0.5
    assert est.median_tri_angle_deg > 3.0


def test_estimate_pair_with_focal_prior_uses_e_l(room_db):
    est = ci.estimate_pair(room_db, 1, 4, focal_prior=300.0, seed=0)
    assert est is not None and est.model == "e_l" and est.focal_source == "prior"
    assert est.lambda1_n == pytest.approx(-0.4096, abs=0.03)


def test_write_cameras_and_reverify_recover_peripheral_matches(room_db, room_pair, tmp_path):
    db = _copy(room_db, tmp_path)
    with pycolmap.Database.open(db) as d:
        before = d.num_inlier_matches()
    cams = ci.cameras_from_initial_pair(db, room_pair)
    ci.write_cameras(db, cams)
    with pycolmap.Database.open(db) as d:
        cam = d.read_camera(cams[0].camera_id)
    assert cam.has_prior_focal_length
    lam, _ = division.lambda_from_camera(cam)
    assert lam == pytest.approx(room_pair.lambda1_n, rel=1e-12)
    assert ci.reverify_pairs(db, THREADS) >= 5
    with pycolmap.Database.open(db) as d:
        after = d.num_inlier_matches()
    assert after >= 0.98 * before


def test_seed_reconstruction_keeps_our_pair_and_pose(room_db, room_pair, tmp_path):
    db = _copy(room_db, tmp_path)
    cams = ci.cameras_from_initial_pair(db, room_pair)
    ci.write_cameras(db, cams)
    ci.reverify_pairs(db, THREADS)
    po = ci.pipeline_options(ci.ReconstructOptions(num_threads=THREADS), ROOM / "images", cams)
    cache, manager = ci.seed_reconstruction(db, room_pair, po)
    rec = manager.get(0)
    assert sorted(rec.reg_image_ids()) == [room_pair.image_id1, room_pair.image_id2]
    assert rec.num_points3D() > 200
    rel = rec.image(room_pair.image_id2).cam_from_world() * rec.image(room_pair.image_id1).cam_from_world().inverse()
    assert _angle_deg(rel.translation, room_pair.t) < 2.0
    models = ci.continue_mapping(cache, manager, po)
    assert models[0].num_reg_images() == 4
    ci.refine_globally(models[0], num_threads=THREADS)
    errs = report.ground_truth_errors(models[0], _gt(ROOM))
    assert errs["ray_angle_error_deg_mean"] < 0.3
    assert errs["rotation_error_deg_median"] < 0.5


@pytest.mark.parametrize("call, message", [
    (lambda db: ci.estimate_pair(db, 1, 1), "must differ"),
    (lambda db: ci.estimate_pair(db, 1, 99), "image_id2: no image 99"),
    (lambda db: ci.estimate_pair(db, 1, 2, method="vote"), "method must be one of"),
    (lambda db: ci.estimate_pair(db, 1, 2, focal_prior=0.0), "focal_prior"),
    (lambda db: ci.initial_pair_candidates(db, max_candidates=0), "max_candidates"),
    (lambda db: ci.initial_pair_candidates(db.parent / "missing.db"), "missing.db does not exist"),
    (lambda db: ci.extract_and_match(db.parent / "x.db", ROOM / "images", []), "image_names"),
    (lambda db: ci.extract_and_match(db.parent / "x.db", ROOM / "nowhere", ["a.jpg"]), "image_dir"),
])
def test_steps_refuse_bad_arguments(room_db, call, message):
    with pytest.raises(ValueError, match=message):
        call(room_db)
    assert not (room_db.parent / "missing.db").exists()  # nothing created on the way


def test_set_camera_model_resets_to_colmap_default(room_db, tmp_path):
    db = _copy(room_db, tmp_path)
    ci.set_camera_model(db, "SIMPLE_RADIAL")
    with pycolmap.Database.open(db) as d:
        cam = d.read_all_cameras()[0]
    assert cam.model.name == "SIMPLE_RADIAL"
    assert list(cam.params) == [1.2 * 640, 320.0, 240.0, 0.0] and not cam.has_prior_focal_length


def test_radial_falls_back_to_colmap_when_no_pair_is_trustworthy(room_db, tmp_path):
    db = _copy(room_db, tmp_path)
    opts = ci.ReconstructOptions(num_threads=THREADS, min_pair_inliers=10**6, show_progress=False)
    result = ci.map_database(db, ROOM / "images", opts)
    assert result.init == "radial"
    assert result.init_info["fallback"].startswith("no trustworthy two-view estimate")
    summary = ci.summarize(result, 4, result.runtime_s)
    assert summary["init"]["fallback"] == result.init_info["fallback"]


# ------------------------------------------------------------- end to end


def _compare(scene, out, images=None):
    image_dir = scene / "images"
    if images is not None:
        image_dir = out.parent / "images"
        image_dir.mkdir()
        for name in images:
            shutil.copyfile(scene / "images" / name, image_dir / name)
    opts = ci.ReconstructOptions(num_threads=THREADS, seed=0, show_progress=False)
    return ci.compare(image_dir, out, opts, scene / "ground_truth")


@pytest.fixture(scope="module")
def room_report(tmp_path_factory):
    return _compare(ROOM, tmp_path_factory.mktemp("room_e2e") / "out")


@pytest.fixture(scope="module")
def courtyard_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("courtyard_e2e") / "out"
    return out, _compare(COURTYARD, out)


@pytest.mark.parametrize("scene", ["room", "courtyard"])
def test_end_to_end_meets_the_targets(scene, room_report, courtyard_report):
    rep = room_report if scene == "room" else courtyard_report[1]
    ours = rep["methods"]["radial"]
    assert ours["init"]["fallback"] is None
    assert ours["num_registered_images"] >= 0.95 * ours["num_images"]
    assert ours["mean_reprojection_error_px"] <= 1.0
    assert ours["rotation_error_deg_median"] <= 0.5
    assert ours["ray_angle_error_deg_mean"] <= 0.3
    assert ours["centre_error_rel_median"] <= 0.01
    cam = ours["cameras"][0]
    assert cam["model"] == "SIMPLE_DIVISION"
    if scene == "room":  # the exact model: f 300, k -0.36
        assert cam["params"][0] == pytest.approx(300.0, rel=0.005)
        assert cam["params"][3] == pytest.approx(-0.36, abs=0.005)
    else:  # the best division fit of the equidistant lens: f 294.56, k -0.3834
        assert cam["params"][0] == pytest.approx(294.56, rel=0.02)
        assert cam["params"][3] == pytest.approx(-0.3834, abs=0.02)


def test_end_to_end_beats_both_baselines_on_the_equidistant_scene(courtyard_report):
    methods = courtyard_report[1]["methods"]
    ours = methods["radial"]
    for name in ("colmap", "colmap-division"):
        base = methods[name]
        assert ours["ray_angle_error_deg_mean"] < base["ray_angle_error_deg_mean"], name
        assert ours["rotation_error_deg_median"] < base["rotation_error_deg_median"], name
        assert ours["centre_error_rel_median"] < base["centre_error_rel_median"], name
    # COLMAP's default camera is off by degrees of viewing-ray angle despite a low reprojection error.
    assert methods["colmap"]["ray_angle_error_deg_mean"] > 2.0
    assert methods["colmap"]["mean_reprojection_error_px"] < 2.0


def test_end_to_end_short_equidistant_sequence_only_ours_is_right(tmp_path):
    # Three consecutive views, triangulation angles of a few degrees: COLMAP's own
    # initialisation either finds no pair (the usual outcome) or, for some image orders,
    # starts with a wrong camera (f ~ 700 px, ~18 deg of ray-angle error). Ours starts right.
    rep = _compare(COURTYARD, tmp_path / "out", ["courtyard_03.jpg", "courtyard_04.jpg", "courtyard_05.jpg"])
    ours = rep["methods"]["radial"]
    assert ours["num_registered_images"] == 3
    assert ours["ray_angle_error_deg_mean"] < 0.3
    assert ours["rotation_error_deg_median"] < 0.5
    for name in ("colmap", "colmap-division"):
        base = rep["methods"][name]
        assert base["num_registered_images"] == 0 or base["ray_angle_error_deg_mean"] > 2.0, (name, base)


def test_end_to_end_outputs_on_disk(courtyard_report):
    out, rep = courtyard_report
    assert not (out / ci.INCOMPLETE_MARKER).exists() and not (out / ci.STAGING_DIR).exists()
    assert json.loads((out / "report.json").read_text())["methods"].keys() == rep["methods"].keys()
    assert (out / "report.html").read_text().count("data:image/png;base64,") == 3  # density, preview, centres
    for name in ci.INIT_METHODS:
        summary = json.loads((out / name / "summary.json").read_text())
        for key in ("num_images", "num_registered_images", "num_points3D", "mean_reprojection_error_px",
                    "mean_track_length", "cameras", "init", "runtime_s"):
            assert key in summary, (name, key)
        rec = pycolmap.Reconstruction(str(out / name / "sparse" / "0"))
        assert rec.num_reg_images() == summary["num_registered_images"]
    init = json.loads((out / "radial" / "summary.json").read_text())["init"]
    assert len(init["pair"]) == 2 and init["num_inliers"] > 100 and init["model"] == "f_l"


def test_geometry_helpers_refuse_bad_input():
    norm = division.Normalization.from_image_size(640, 480)
    with pytest.raises(ValueError, match="points_px contains a non-finite"):
        ci.grid_coverage([[np.nan, 1.0]], 640, 480)
    with pytest.raises(ValueError, match="width must be positive"):
        ci.grid_coverage([[1.0, 1.0]], 0, 480)
    with pytest.raises(ValueError, match="focal must be positive"):
        ci.calibrated_rays([[1.0, 1.0]], 0.0, -0.1, norm)
    with pytest.raises(ValueError, match="norm must be"):
        ci.calibrated_rays([[1.0, 1.0]], 300.0, -0.1, None)
    assert ci.grid_coverage([[1.0, 1.0], [639.0, 479.0]], 640, 480, cells=2) == 0.5
