"""Per-camera calibration from many pairs: what one pair says about λ and f
(observability), how pairs are pooled, and the whole stage on real databases
of rendered scenes (one camera; a rig with a camera per folder)."""

import shutil
from pathlib import Path

import numpy as np
import pycolmap
import pytest

from radialinit import calibrate, division
from radialinit.calibrate import CalibrationOptions
from radialinit.database import extract_and_match, quiet_colmap
from radialinit.synthetic import rotation_matrix
from radialinit.two_view import estimate_two_view

EXAMPLE = Path(__file__).resolve().parents[1] / "example_data"
ROOM = EXAMPLE / "room_division"
THREADS = 2
OPTS = CalibrationOptions(num_threads=THREADS)
GRID = OPTS.grid

quiet_colmap()


def _pair(R, t, lam=-0.4, focal_n=0.6, n=600, noise_px=0.5, size=(640, 480), seed=0):
    """Pixel matches of random points 0.5–5 m in front of camera 1, seen by a
    division camera (normalized λ, focal in units of s) at ``cam2_from_cam1 = (R, t)``."""
    rng = np.random.default_rng(seed)
    s = max(size) / 2.0
    norm = division.Normalization.from_image_size(*size)
    d = rng.uniform(0.5, 5.0, n)
    dirs = np.column_stack([rng.uniform(-1.2, 1.2, (n, 2)), np.ones(n)])
    X1 = dirs / np.linalg.norm(dirs, axis=1, keepdims=True) * d[:, None]
    X2 = X1 @ np.asarray(R).T + t
    out = []
    for X in (X1, X2):
        xu = focal_n * X[:, :2] / X[:, 2:]
        out.append(norm.denormalize(division.distort(xu, lam)) + rng.normal(0, noise_px, (n, 2)))
    ok = np.all(np.isfinite(np.hstack(out)), axis=1) & (X2[:, 2] > 0.1)
    for x in out:
        ok &= (x[:, 0] > 0) & (x[:, 0] < size[0]) & (x[:, 1] > 0) & (x[:, 1] < size[1])
    return out[0][ok], out[1][ok], norm


def _profile(x1, x2, norm, seed=0):
    res = estimate_two_view(x1, x2, (640, 480), model="f_l", solver="f_l_9pt", threshold_px=OPTS.threshold_px,
                            method="ransac", lambda_range=(OPTS.lambda_min, OPTS.lambda_max), seed=seed)
    assert res.success
    return calibrate.lambda_profile(res.F, res.lambda1, norm.normalize(x1), norm.normalize(x2), norm.scale,
                                    norm.scale, GRID, OPTS.threshold_px)


WIDE = (rotation_matrix([0.2, 1.0, 0.1], 0.35), np.array([-0.8, 0.1, 0.2]))  # sideways, rotating
FORWARD = (rotation_matrix([0.3, 1.0, 0.0], 0.002), np.array([0.0, 0.0, -0.02]))  # 2 cm forward, 0.1°


def test_a_wide_baseline_pair_determines_lambda():
    x1, x2, norm = _pair(*WIDE)
    prof = _profile(x1, x2, norm)
    assert GRID[np.argmin(prof)] == pytest.approx(-0.4, abs=0.11)
    assert calibrate.lambda_margin(prof, GRID, OPTS.lambda_separation) >= OPTS.min_lambda_margin


def test_a_forward_moving_pair_does_not_determine_lambda():
    # Points move along radial lines, where distortion acts: a wrong λ fits as well.
    margins = []
    for seed in range(3):
        x1, x2, norm = _pair(*FORWARD, seed=seed)
        margins.append(calibrate.lambda_margin(_profile(x1, x2, norm, seed), GRID, OPTS.lambda_separation))
    assert max(margins) < OPTS.min_lambda_margin, margins


def test_lambda_margin_sees_a_second_mode():
    prof = np.abs(GRID + 0.4) * 40.0
    assert calibrate.lambda_margin(prof, GRID, 0.4) == pytest.approx(16.0)
    prof2 = np.minimum(prof, np.abs(GRID - 0.3) * 40.0 + 1.0)  # a second valley, one inlier higher
    assert calibrate.lambda_margin(prof2, GRID, 0.4) == pytest.approx(1.0)


def _bowl(centre, depth=40.0):
    return np.minimum(np.abs(GRID - centre) * depth, 30.0)


def test_pooling_lets_no_single_pair_outweigh_the_others():
    # Three pairs agree on λ = −0.4; one very confident outlier says +0.3.
    profiles = [_bowl(-0.4), _bowl(-0.38), _bowl(-0.42), _bowl(0.3, depth=1000.0)]
    lam, margin, second = calibrate.pool_lambda(profiles, GRID, clip=OPTS.profile_clip, separation=0.4)
    assert lam == pytest.approx(-0.4, abs=0.05)
    assert margin > 1.0 and second >= 0.0  # the outlier's mode is the runner-up


def test_an_ambiguous_pair_does_not_decide_the_sign():
    # The forward pair's own minimum may fall on the wrong side; it must not vote.
    x1, x2, norm = _pair(*FORWARD, lam=-0.4, seed=4)
    ambiguous = _profile(x1, x2, norm, seed=4)
    assert calibrate.lambda_margin(ambiguous, GRID, OPTS.lambda_separation) < OPTS.min_lambda_margin
    wide = [_profile(*_pair(*WIDE, seed=s)[:2], norm, seed=s) for s in (5, 6)]
    informative = [p for p in wide + [ambiguous]
                   if calibrate.lambda_margin(p, GRID, OPTS.lambda_separation) >= OPTS.min_lambda_margin]  # ~500 inliers
    assert len(informative) == 2
    lam, _, _ = calibrate.pool_lambda(informative, GRID, OPTS.profile_clip, OPTS.lambda_separation)
    assert lam == pytest.approx(-0.4, abs=0.1)


def test_focal_evidence_rises_only_when_f_is_determined():
    norm = division.Normalization.from_image_size(640, 480)
    for (R, t), informative in ((WIDE, True), ((np.eye(3), np.array([-0.5, 0.1, 0.05])), False)):
        x1, x2, _ = _pair(R, t, noise_px=0.0)
        res = estimate_two_view(x1, x2, (640, 480), model="f_l", solver="f_l_9pt", threshold_px=1.0,
                                lambda_range=(-0.41, -0.39), seed=0)
        f, gap, rise = calibrate.focal_evidence(res.F, norm, norm)
        if informative:
            assert f == pytest.approx(0.6 * 320.0, rel=0.02) and gap < 0.01 and rise > max(OPTS.min_focal_rise, 2 * gap)
        else:  # pure translation: E = [t]x for every focal, the gap is flat
            assert rise < OPTS.min_focal_rise


def test_pool_focal_is_a_weighted_median():
    f, spread = calibrate.pool_focal([100.0, 200.0, 210.0, 5000.0], [1.0, 1.0, 1.0, 1.0])
    assert 199.99 <= f <= 210.01 and spread > 0
    assert calibrate.pool_focal([100.0, 200.0], [10.0, 1.0])[0] == pytest.approx(100.0)


@pytest.fixture(scope="module")
def room_db(tmp_path_factory):
    db = tmp_path_factory.mktemp("calib_room") / "database.db"
    extract_and_match(db, ROOM / "images", sorted(p.name for p in (ROOM / "images").iterdir())[:8],
                      num_threads=THREADS)
    return db


def _content(db_path):
    with pycolmap.Database.open(db_path) as db:
        return ([str(c) for c in db.read_all_cameras()], db.num_matches(), db.num_inlier_matches(),
                db.num_verified_image_pairs())


def test_calibrate_cameras_on_the_room(room_db):
    before = _content(room_db)
    calib, evidence, stats = calibrate.calibrate_cameras(room_db, ROOM / "images", OPTS)
    assert _content(room_db) == before  # only read
    (cal,) = calib.values()
    assert cal.trusted, cal.reason
    assert cal.principal_point_source == "image centre"  # the field covers the sensor: no circle
    assert cal.lambda_n == pytest.approx(-0.4096, abs=0.03)
    assert cal.focal == pytest.approx(300.0, rel=0.03)
    assert cal.num_lambda_pairs >= 5 and cal.num_focal_pairs >= 3
    cam = cal.camera()
    assert cam.model.name == "SIMPLE_DIVISION" and cam.has_prior_focal_length
    assert cam.params[3] == pytest.approx(-0.36, abs=0.03)
    assert stats["num_pairs"] == len(evidence) > 10 and stats["pairs_per_s"] > 0
    names = {e.image1 for e in evidence} | {e.image2 for e in evidence}
    assert all(n.startswith("room_") for n in names)  # pairs are named by file name
    assert any(v.lambda_informative for e in evidence for v in e.votes)


def test_calibration_is_deterministic_and_independent_of_threads(room_db):
    a = calibrate.calibrate_cameras(room_db, ROOM / "images", CalibrationOptions(num_threads=1, seed=3))[0]
    b = calibrate.calibrate_cameras(room_db, ROOM / "images", CalibrationOptions(num_threads=2, seed=3))[0]
    assert a[1].to_dict() == b[1].to_dict()


def test_too_little_evidence_is_not_trusted(room_db, tmp_path):
    opts = CalibrationOptions(num_threads=THREADS, min_lambda_pairs=1000)
    (cal,) = calibrate.calibrate_cameras(room_db, ROOM / "images", opts)[0].values()
    assert not cal.trusted and "informative pairs" in cal.reason


def test_calibrate_refuses_a_missing_database(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        calibrate.calibrate_cameras(tmp_path / "none.db")
    assert not (tmp_path / "none.db").exists()
