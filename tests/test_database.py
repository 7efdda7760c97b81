"""Inputs and the COLMAP database: the image folder, features and matches,
cameras written into the database and pairs re-verified with them."""

import shutil
from pathlib import Path

import cv2
import numpy as np
import pycolmap
import pytest

from radialinit import database as dbm
from radialinit.errors import ReconstructionError

EXAMPLE = Path(__file__).resolve().parents[1] / "example_data"
ROOM = EXAMPLE / "room_division"
THREADS = 2

dbm.quiet_colmap()

def _write_images(folder, sizes, seed=0):
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    for i, (w, h) in enumerate(sizes):
        cv2.imwrite(str(folder / f"im{i}.png"), (rng.random((h, w)) * 255).astype(np.uint8))


def test_list_images_sorted_relative_and_filtered(tmp_path):
    _write_images(tmp_path / "a", [(32, 24)] * 2)
    _write_images(tmp_path / "b", [(32, 24)])
    (tmp_path / "notes.txt").write_text("x")
    assert dbm.list_images(tmp_path) == ["a/im0.png", "a/im1.png", "b/im0.png"]


@pytest.mark.parametrize("make, message", [
    (lambda p: None, "does not exist"),
    (lambda p: p.mkdir(), "no images"),
    (lambda p: p.write_text("x"), "is not a folder"),
])
def test_list_images_refuses_missing_or_empty(tmp_path, make, message):
    target = tmp_path / "images"
    make(target)
    with pytest.raises(ReconstructionError, match=message):
        dbm.list_images(target)


def test_check_images_refuses_corrupt_and_mixed_sizes(tmp_path):
    _write_images(tmp_path, [(32, 24), (32, 24)])
    assert dbm.check_images(tmp_path, dbm.list_images(tmp_path), "single") == {"im0.png": (32, 24), "im1.png": (32, 24)}
    (tmp_path / "im2.jpg").write_bytes(b"\xff\xd8 not really a jpeg")
    with pytest.raises(ReconstructionError, match="cannot read image .*im2.jpg"):
        dbm.check_images(tmp_path, dbm.list_images(tmp_path), "single")
    (tmp_path / "im2.jpg").unlink()
    _write_images(tmp_path / "sub", [(40, 30)])
    names = dbm.list_images(tmp_path)
    with pytest.raises(ReconstructionError, match="different sizes"):
        dbm.check_images(tmp_path, names, "single")
    assert len(dbm.check_images(tmp_path, names, "per-folder")) == 3
    assert len(dbm.check_images(tmp_path, names, "per-image")) == 3


def test_check_images_needs_two(tmp_path):
    _write_images(tmp_path, [(32, 24)])
    with pytest.raises(ReconstructionError, match="at least two images"):
        dbm.check_images(tmp_path, dbm.list_images(tmp_path), "single")



ROOM_SUBSET = ["room_03.jpg", "room_04.jpg", "room_05.jpg", "room_06.jpg"]


@pytest.fixture(scope="module")
def room_db(tmp_path_factory):
    """Features and matches of four room images (exact division model)."""
    db = tmp_path_factory.mktemp("room") / "database.db"
    dbm.extract_and_match(db, ROOM / "images", ROOM_SUBSET, num_threads=THREADS)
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



def test_set_camera_model_resets_to_colmap_default(room_db, tmp_path):
    db = _copy(room_db, tmp_path)
    dbm.set_camera_model(db, "SIMPLE_RADIAL")
    with pycolmap.Database.open(db) as d:
        cam = d.read_all_cameras()[0]
    assert cam.model.name == "SIMPLE_RADIAL"
    assert list(cam.params) == [1.2 * 640, 320.0, 240.0, 0.0] and not cam.has_prior_focal_length




def test_write_cameras_and_reverify_with_relative_poses(room_db, tmp_path):
    db = _copy(room_db, tmp_path)
    cam = pycolmap.Camera(model="SIMPLE_DIVISION", width=640, height=480, params=[300.0, 320.0, 240.0, -0.36])
    cam.camera_id = 1
    dbm.write_cameras(db, [cam])
    with pycolmap.Database.open(db) as d:
        stored = d.read_camera(1)
    assert stored.has_prior_focal_length and list(stored.params) == [300.0, 320.0, 240.0, -0.36]
    assert dbm.reverify_pairs(db, THREADS, compute_relative_pose=True) >= 5
    with pycolmap.Database.open(db) as d:
        g = d.read_two_view_geometry(1, 4)
    assert g.cam2_from_cam1 is not None and len(g.inlier_matches) > 100


@pytest.mark.parametrize("call, message", [
    (lambda db: dbm.open_database(db.parent / "missing.db"), "missing.db does not exist"),
    (lambda db: dbm.extract_and_match(db.parent / "x.db", ROOM / "images", []), "image_names"),
    (lambda db: dbm.extract_and_match(db.parent / "x.db", ROOM / "nowhere", ["a.jpg"]), "image_dir"),
])
def test_steps_refuse_bad_arguments(room_db, call, message):
    with pytest.raises(ValueError, match=message):
        call(room_db)
    assert not (room_db.parent / "missing.db").exists()  # nothing created on the way
