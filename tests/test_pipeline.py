"""The whole run, end to end on the example scenes against ground truth (one
``compare`` per scene, shared through module-scoped fixtures), the fallback to
COLMAP's default, and determinism."""

import json
import shutil
from pathlib import Path

import numpy as np
import pycolmap
import pytest

from radialinit import outputs, pipeline
from radialinit.database import extract_and_match, quiet_colmap

EXAMPLE = Path(__file__).resolve().parents[1] / "example_data"
ROOM = EXAMPLE / "room_division"
COURTYARD = EXAMPLE / "courtyard_equidistant"
THREADS = 2

quiet_colmap()


# ------------------------------------------------------------- end to end


def _compare(scene, out, images=None):
    image_dir = scene / "images"
    if images is not None:
        image_dir = out.parent / "images"
        image_dir.mkdir()
        for name in images:
            shutil.copyfile(scene / "images" / name, image_dir / name)
    opts = pipeline.ReconstructOptions(num_threads=THREADS, seed=0, show_progress=False)
    return pipeline.compare(image_dir, out, opts, scene / "ground_truth")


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
        assert cam["params"]["f"] == pytest.approx(300.0, rel=0.005)
        assert cam["params"]["k"] == pytest.approx(-0.36, abs=0.005)
    else:  # the best division fit of the equidistant lens: f 294.56, k -0.3834
        assert cam["params"]["f"] == pytest.approx(294.56, rel=0.02)
        assert cam["params"]["k"] == pytest.approx(-0.3834, abs=0.02)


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
    # starts with a wrong camera (f ~ 700 px, ~18 deg of ray-angle error). Ours starts right
    # (measured 0.07 deg; 0.51 deg when the seed kept the initial pair's two-view tracks).
    # "Right" is the bar ours meets: COLMAP's result here is not the same in every run
    # (2026-12-23: colmap-division 18.3 deg in every standalone run, 0.72 deg once in a
    # full-suite run), so a baseline passes only if it registers nothing or misses that bar.
    rep = _compare(COURTYARD, tmp_path / "out", ["courtyard_03.jpg", "courtyard_04.jpg", "courtyard_05.jpg"])
    ours = rep["methods"]["radial"]
    assert ours["num_registered_images"] == 3
    right_deg = 0.3
    assert ours["ray_angle_error_deg_mean"] < right_deg
    assert ours["rotation_error_deg_median"] < 0.5
    for name in ("colmap", "colmap-division"):
        base = rep["methods"][name]
        assert base["num_registered_images"] == 0 or base["ray_angle_error_deg_mean"] > right_deg, (name, base)


def test_end_to_end_outputs_on_disk(courtyard_report):
    out, rep = courtyard_report
    assert not (out / outputs.INCOMPLETE_MARKER).exists() and not (out / outputs.STAGING_DIR).exists()
    assert json.loads((out / "report.json").read_text())["methods"].keys() == rep["methods"].keys()
    assert (out / "report.html").read_text().count("data:image/png;base64,") == 4  # + radial profiles
    for name in pipeline.INIT_METHODS:
        summary = json.loads((out / name / "summary.json").read_text())
        for key in ("num_images", "num_registered_images", "num_points3D", "mean_reprojection_error_px",
                    "mean_track_length", "cameras", "init", "runtime_s"):
            assert key in summary, (name, key)
        rec = pycolmap.Reconstruction(str(out / name / "sparse" / "0"))
        assert rec.num_reg_images() == summary["num_registered_images"]
    init = json.loads((out / "radial" / "summary.json").read_text())["init"]
    assert len(init["initial_pair"]["pair"]) == 2 and init["initial_pair"]["num_inliers"] > 100
    assert init["initial_pairs_passed_over"] == []  # the best pair's seed grows
    assert init["robust_refinement"] is False  # no coherent outliers in a rendered static scene
    (cal,) = init["calibration"].values()
    assert cal["trusted"] and cal["num_lambda_pairs"] >= 5 and cal["num_focal_pairs"] >= 3
    pairs = init["pairs"]
    assert len(pairs) > 20 and all(p["image1"].startswith("courtyard_") for p in pairs)
    assert {"lambda_margin", "lambda_informative", "focal_rise", "focal_informative"} <= set(pairs[0]["votes"][0])


@pytest.fixture(scope="module")
def room_subset_db(tmp_path_factory):
    db = tmp_path_factory.mktemp("pipeline_room") / "database.db"
    extract_and_match(db, ROOM / "images", [f"room_{i:02d}.jpg" for i in range(2, 8)], num_threads=THREADS)
    return db


def _map(db, tmp_path, name, **kw):
    copy = tmp_path / f"{name}.db"
    shutil.copyfile(db, copy)
    opts = pipeline.ReconstructOptions(num_threads=THREADS, show_progress=False, **kw)
    return pipeline.map_database(copy, ROOM / "images", opts)


def test_untrusted_calibration_falls_back_to_colmaps_real_default(room_subset_db, tmp_path):
    result = _map(room_subset_db, tmp_path, "fallback", min_pair_inliers=10**6)
    assert result.init == "radial" and result.models
    assert result.init_info["fallback"] == "no verified pair with enough inliers and parallax"
    assert result.init_info["fallback_method"] == "colmap"
    summary = outputs.summarize(result, 6, result.runtime_s)
    assert summary["init"]["fallback"] == result.init_info["fallback"]
    assert {c["model"] for c in summary["cameras"]} == {"SIMPLE_RADIAL"}  # COLMAP's default camera, not ours


def _state(rec):
    return (sorted(rec.reg_image_ids()), rec.num_points3D(),
            {i: np.asarray(c.params) for i, c in rec.cameras.items()},
            {i: rec.image(i).cam_from_world().matrix() for i in rec.reg_image_ids()})


def test_same_input_options_and_seed_give_the_same_model(room_subset_db, tmp_path):
    a, b = (_map(room_subset_db, tmp_path, n, seed=7) for n in ("a", "b"))
    assert a.init_info["fallback"] is None and a.init_info["initial_pair"] == b.init_info["initial_pair"]
    assert a.init_info["calibration"] == b.init_info["calibration"]
    sa, sb = _state(a.models[0]), _state(b.models[0])
    assert sa[0] == sb[0] and sa[1] == sb[1]
    for i in sa[2]:
        np.testing.assert_allclose(sa[2][i], sb[2][i], rtol=1e-9, atol=1e-12)
    for i in sa[3]:
        np.testing.assert_allclose(sa[3][i], sb[3][i], atol=1e-9)


@pytest.mark.parametrize("field, value, message", [
    ("init", "bogus", "init must be one of"),
    ("camera_mode", "per-rig", "camera_mode must be one of"),
    ("focal_prior", -3.0, "focal_prior"),
    ("num_threads", 0, "num_threads"),
    ("seed", -1, "seed"),
    ("threshold_px", 0.0, "threshold_px"),
    ("min_pair_inliers", 3, "min_pair_inliers"),
    ("robust_refinement", "yes", "robust_refinement must be None"),
])
def test_options_check_names_the_field(field, value, message):
    with pytest.raises(ValueError, match=message):
        pipeline.ReconstructOptions(**{field: value}).check()


def test_an_ambiguous_lambda_is_settled_by_more_than_two_views(room_subset_db, tmp_path, monkeypatch):
    # Every camera declared ambiguous: its second mode is mapped too, and the views decide.
    result = _map(room_subset_db, tmp_path, "ambiguous", threshold_px=2.0)
    assert "lambda_candidates" not in result.init_info  # the room's pairs leave no doubt
    copy = tmp_path / "forced.db"
    shutil.copyfile(room_subset_db, copy)
    opts = pipeline.ReconstructOptions(num_threads=THREADS, show_progress=False)
    forced = pipeline._calibration_options(opts)
    forced.ambiguity_margin = 1e9
    monkeypatch.setattr(pipeline, "_calibration_options", lambda o: forced)
    result = pipeline.map_database(copy, ROOM / "images", opts)
    trials = result.init_info["lambda_candidates"]
    assert len(trials) == 2 and result.init_info["lambda_candidate_chosen"] == 0
    primary, second = (t["lambda_n"]["1"] for t in trials)
    assert primary == pytest.approx(-0.4096, abs=0.05) and abs(second - primary) >= 0.4
    assert trials[0]["num_registered_images"] >= trials[1]["num_registered_images"]
    assert result.init_info["calibration"]["1"]["lambda_n"] == primary
    assert not list(tmp_path.glob("lambda_trial_*"))  # the trial copies are gone
