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


# ------------------------------------------------ unreadable images


def test_check_images_skips_unreadable_with_a_warning_when_asked(tmp_path, caplog):
    _write_images(tmp_path, [(32, 24)] * 2)
    (tmp_path / "bad.jpg").write_bytes(b"\xff\xd8 not really a jpeg")
    names = dbm.list_images(tmp_path)
    with pytest.raises(ReconstructionError, match="cannot read image .*bad.jpg.*--skip-unreadable"):
        dbm.check_images(tmp_path, names, "single")
    with caplog.at_level("WARNING", logger="radialinit"):
        sizes = dbm.check_images(tmp_path, names, "single", skip_unreadable=True)
    assert list(sizes) == ["im0.png", "im1.png"]
    assert "skipping unreadable image bad.jpg" in caplog.text
    (tmp_path / "im1.png").write_bytes(b"broken too")
    with pytest.raises(ReconstructionError, match="at least two images, found 1 readable .*2 unreadable skipped"):
        dbm.check_images(tmp_path, names, "single", skip_unreadable=True)


# ------------------------------------------------ a given database


def _sha(path):
    import hashlib

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@pytest.mark.parametrize("make, message", [
    (lambda p: p.write_bytes(b""), "is an empty file, not a COLMAP database"),
    (lambda p: p.write_bytes(np.random.default_rng(0).bytes(4096)),
     "is not a COLMAP database \\(not an SQLite file\\)"),
    (lambda p: __import__("sqlite3").connect(p).execute("CREATE TABLE notes (x)").connection.commit(),
     "is an SQLite file but not a COLMAP database"),
    (lambda p: None, "does not exist"),
    (lambda p: p.mkdir(), "is not a file"),
])
def test_inspect_database_says_what_is_not_a_database(tmp_path, make, message):
    path = tmp_path / "given.db"
    make(path)
    digest = _sha(path) if path.is_file() else None
    with pytest.raises(ReconstructionError, match=message):
        dbm.inspect_database(path)
    if digest is not None:
        assert _sha(path) == digest
    assert [p.name for p in tmp_path.iterdir()] == (["given.db"] if path.exists() else [])  # nothing beside it


def test_check_database_names_the_mismatch_and_wrong_sizes(room_db):
    sizes = {n: (640, 480) for n in ROOM_SUBSET}
    contents = dbm.check_database(room_db, ROOM / "images", ROOM_SUBSET, sizes)
    assert contents.names == ROOM_SUBSET and contents.num_matched_pairs == 6
    other = ["room_03.jpg", "room_04.jpg", "room_09.jpg"]
    with pytest.raises(ReconstructionError, match=r"does not belong to the images in .*: 2 of its 4 images are not in "
                                                  r"the folder \(room_05.jpg, room_06.jpg\); 1 images of the folder "
                                                  r"are not in it \(room_09.jpg\)"):
        dbm.check_database(room_db, ROOM / "images", other)
    # A subset of the folder is fine when asked (the API), not for a run
    dbm.check_database(room_db, ROOM / "images", ROOM_SUBSET + ["room_09.jpg"], all_images=False)
    with pytest.raises(ReconstructionError, match="describes image room_03.jpg as 640x480, but the file .* is 320x240"):
        dbm.check_database(room_db, ROOM / "images", ROOM_SUBSET, {**sizes, "room_03.jpg": (320, 240)})


def _per_image_copy(room_db, tmp_path):
    db = _copy(room_db, tmp_path)
    assert dbm.apply_camera_mode(db, "per-image").endswith("from 1 camera into 4 cameras")
    return db


def _groups(db):
    with pycolmap.Database.open(db) as d:
        images = {im.image_id: im for im in d.read_all_images()}
        frames = d.read_all_frames()
        rigs = d.read_all_rigs()
        cams = d.read_all_cameras()
    for f in frames:  # every frame: one image, in its camera's rig
        (data,) = f.data_ids
        assert data.sensor_id.id == images[data.id].camera_id == f.rig_id
    assert sorted(r.rig_id for r in rigs) == sorted(c.camera_id for c in cams)
    return sorted(sorted(im.name for im in images.values() if im.camera_id == c.camera_id) for c in cams)


def test_apply_camera_mode_regroups_the_copy_and_keeps_features_and_matches(room_db, tmp_path):
    db = _per_image_copy(room_db, tmp_path)
    assert _groups(db) == [[n] for n in ROOM_SUBSET]
    assert dbm.apply_camera_mode(db, "per-image") is None  # already so
    assert dbm.apply_camera_mode(db, "single").endswith("from 4 cameras into 1 camera")
    assert _groups(db) == [ROOM_SUBSET]
    with pycolmap.Database.open(db) as d, pycolmap.Database.open(room_db) as r:
        assert d.num_keypoints() == r.num_keypoints() and d.num_matches() == r.num_matches()
        (cam,) = d.read_all_cameras()
        assert cam.model.name == "SIMPLE_DIVISION" and list(cam.params) == [768.0, 320.0, 240.0, 0.0]
        cache = pycolmap.DatabaseCache.create(d, pycolmap.DatabaseCacheOptions())
    assert cache.num_images() == 4


def test_apply_camera_mode_refuses_mixed_sizes_and_rigs(room_db, tmp_path):
    db = _per_image_copy(room_db, tmp_path)
    import sqlite3

    con = sqlite3.connect(db)
    with con:
        con.execute("UPDATE cameras SET width = 320, height = 240 WHERE camera_id = 2")
    digest = _sha(db)
    with pytest.raises(ReconstructionError, match=r"different sizes \(320x240, 640x480\) .* cannot share one camera"):
        dbm.apply_camera_mode(db, "single")
    assert _sha(db) == digest
    with con:
        con.execute("UPDATE cameras SET width = 640, height = 480 WHERE camera_id = 2")
        con.execute("INSERT INTO rig_sensors (rig_id, sensor_id, sensor_type, sensor_from_rig) VALUES (1, 2, 0, NULL)")
    con.close()
    with pytest.raises(ReconstructionError, match="defines camera rigs; --camera-mode single cannot regroup"):
        dbm.check_database(db, ROOM / "images", ROOM_SUBSET, camera_mode="single")


def test_reuse_matches_a_database_with_features_but_no_matches(room_db, tmp_path, caplog):
    db = _copy(room_db, tmp_path)
    with pycolmap.Database.open(db) as d:
        d.clear_two_view_geometries()
        d.clear_matches()
        keypoints = d.read_keypoints(1)
    with caplog.at_level("INFO", logger="radialinit"):
        dbm.reuse_database(db, ROOM / "images", "single", THREADS)
    assert "has no matches: matching its images (exhaustive)" in caplog.text
    assert "cameras are replaced by SIMPLE_DIVISION" in caplog.text
    with pycolmap.Database.open(db) as d:
        assert d.num_matched_image_pairs() == 6 and d.num_verified_image_pairs() >= 5
        np.testing.assert_array_equal(d.read_keypoints(1), keypoints)  # the features kept, not re-extracted


def test_reuse_extracts_features_an_image_lacks(room_db, tmp_path, caplog):
    db = _copy(room_db, tmp_path)
    import sqlite3

    con = sqlite3.connect(db)
    with con:
        con.execute("DELETE FROM keypoints WHERE image_id = 4")
        con.execute("DELETE FROM descriptors WHERE image_id = 4")
    con.close()
    with caplog.at_level("INFO", logger="radialinit"):
        dbm.reuse_database(db, ROOM / "images", "single", THREADS)
    assert "extracting the features of 1 database images that have none (room_06.jpg)" in caplog.text
    with pycolmap.Database.open(db) as d:
        assert d.num_keypoints_for_image(4) > 100 and len(d.read_two_view_geometry(1, 4).inlier_matches) > 100


def test_prepare_database_copies_checks_and_leaves_the_source_unchanged(room_db, tmp_path):
    (tmp_path / "src").mkdir()
    source = _per_image_copy(room_db, tmp_path / "src")
    digest = _sha(source)
    dbm.prepare_database(tmp_path / "run.db", ROOM / "images", ROOM_SUBSET, "single", THREADS,
                         source_database=source, image_sizes={n: (640, 480) for n in ROOM_SUBSET})
    assert _sha(source) == digest
    assert _groups(tmp_path / "run.db") == [ROOM_SUBSET]
    with pytest.raises(ReconstructionError, match="does not belong"):
        dbm.prepare_database(tmp_path / "other.db", ROOM / "images", ROOM_SUBSET[:3], source_database=source)
    assert not (tmp_path / "other.db").exists()
