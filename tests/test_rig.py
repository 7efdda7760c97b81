"""The rendered rig capture (example_data/rig_fisheye): four different fisheye
lenses on one head, forward motion, a moving hand. Every camera gets its own
calibration from many pairs, none copied from another."""

import json
from pathlib import Path

import pytest

from radialinit import calibrate
from radialinit.database import extract_and_match, list_images, quiet_colmap

RIG = Path(__file__).resolve().parents[1] / "example_data" / "rig_fisheye"
THREADS = 2
FRAMES = 6  # of 10 per camera: enough pairs 4-5 frames apart, half the matching time

quiet_colmap()


@pytest.fixture(scope="module")
def rig_calibration(tmp_path_factory):
    db = tmp_path_factory.mktemp("rig") / "database.db"
    names = [n for n in list_images(RIG / "images") if int(n[-6:-4]) < FRAMES]
    extract_and_match(db, RIG / "images", names, camera_mode="per-folder", num_threads=THREADS)
    calib, evidence, stats = calibrate.calibrate_cameras(db, RIG / "images",
                                                         calibrate.CalibrationOptions(num_threads=THREADS))
    scene = json.loads((RIG / "scene.json").read_text())
    return calib, evidence, {c["camera_id"]: c for c in scene["cameras"]}


def test_every_camera_is_calibrated_on_its_own(rig_calibration):
    calib, _, truth = rig_calibration
    assert sorted(calib) == sorted(truth)
    for cid, cal in calib.items():
        fit = truth[cid]["best_division_fit"]
        assert cal.trusted, (cid, cal.reason)
        # None of the lenses is a division lens: measured 0.04-0.16 from the fit's λ_n on these frames.
        assert cal.lambda_n == pytest.approx(fit["lambda_n"], abs=0.25), cid
        assert cal.focal == pytest.approx(fit["f"], rel=0.25), cid
    lams = sorted(cal.lambda_n for cal in calib.values())
    assert lams[-1] - lams[0] > 0.5  # four lenses, four λ's (−0.35 … −1.28)


def test_principal_points_from_the_image_circles(rig_calibration):
    calib, _, truth = rig_calibration
    for cid, cal in calib.items():
        assert cal.principal_point_source == "image circle", cid
        true = truth[cid]["principal_point"]
        assert abs(cal.principal_point[0] - true[0]) < 1.0 and abs(cal.principal_point[1] - true[1]) < 1.0, cid


def test_consecutive_frames_do_not_vote_on_lambda(rig_calibration):
    # 1.8 cm of forward motion: a frame and the next one say nothing about λ.
    _, evidence, _ = rig_calibration
    consecutive = [e for e in evidence if e.camera_id1 == e.camera_id2 and e.votes
                   and abs(int(e.image1[-6:-4]) - int(e.image2[-6:-4])) == 1]
    assert consecutive
    share = sum(e.votes[0].lambda_informative for e in consecutive) / len(consecutive)
    assert share < 0.5, share
