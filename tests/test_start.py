"""The start: triangulation angles, the initial pair chosen for parallax, and
the reconstruction seeded with its verified pose."""

import shutil

import numpy as np
import pycolmap
import pytest

from radialinit import start
from radialinit.database import quiet_colmap
from radialinit.mapping import continue_mapping, pipeline_options
from room_data import ROOM, verified_room_database

THREADS = 2

quiet_colmap()


def _angle_deg(u, v):
    u, v = np.asarray(u, float), np.asarray(v, float)
    return float(np.degrees(np.arccos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v), -1, 1))))


def test_triangulation_angles():
    rng = np.random.default_rng(1)
    X = rng.uniform([-2, -2, 4], [2, 2, 8], size=(50, 3))
    R = pycolmap.Rotation3d(np.array([0.0, 0.2, 0.0])).matrix()
    t = np.array([-1.0, 0.0, 0.1])
    X2 = X @ R.T + t
    r1 = X / np.linalg.norm(X, axis=1, keepdims=True)
    r2 = X2 / np.linalg.norm(X2, axis=1, keepdims=True)
    c2 = -R.T @ t
    expected = [_angle_deg(x, x - c2) for x in X]
    np.testing.assert_allclose(start.triangulation_angles_deg(r1, r2, R, t), expected, atol=1e-9)
    # A point behind camera 1 has no angle.
    assert np.isnan(start.triangulation_angles_deg(-r1[:1], r2[:1], R, t)[0])


@pytest.fixture(scope="module")
def room_db(tmp_path_factory):
    """Four room images, verified with the true camera (exact division model) and relative poses."""
    db = tmp_path_factory.mktemp("start_room") / "database.db"
    verified_room_database(db, ["room_03.jpg", "room_04.jpg", "room_05.jpg", "room_06.jpg"], THREADS)
    return db


def test_choose_initial_pair_prefers_parallax_then_inliers(room_db):
    rows, names = start._verified_pairs(room_db)
    assert len(rows) == 6
    init = start.choose_initial_pair(room_db, min_inliers=100)
    assert init is not None and init.num_inliers >= 100
    eligible = [r for r in rows if r[2] >= 100 and r[3] >= init.min_tri_angle_deg]
    assert init.num_inliers == max(r[2] for r in eligible)
    assert init.tri_angle_deg >= init.min_tri_angle_deg
    gt = pycolmap.Reconstruction(str(ROOM / "ground_truth"))
    a, b = (gt.find_image_with_name(n).cam_from_world() for n in init.image_names)
    rel = b * a.inverse()
    assert _angle_deg(init.t, rel.translation) < 2.0
    R_err = init.R @ rel.rotation.matrix().T
    assert np.degrees(np.arccos(np.clip((np.trace(R_err) - 1) / 2, -1, 1))) < 0.5
    # No pair reaches 90°: the bound relaxes to the next step.
    relaxed = start.choose_initial_pair(room_db, 100, tri_angle_steps=(90.0, 1.0))
    assert relaxed is not None and relaxed.min_tri_angle_deg == 1.0
    assert start.choose_initial_pair(room_db, min_inliers=10**6) is None


def test_seed_reconstruction_keeps_the_pair_and_pose(room_db, tmp_path):
    db = tmp_path / "database.db"
    shutil.copyfile(room_db, db)
    init = start.choose_initial_pair(db)
    with pycolmap.Database.open(db) as d:
        cams = d.read_all_cameras()
    po = pipeline_options(THREADS, 0, ROOM / "images", cams, refine_intrinsics=False)
    cache, manager = start.seed_reconstruction(db, init, po)
    rec = manager.get(0)
    assert sorted(rec.reg_image_ids()) == sorted([init.image_id1, init.image_id2])
    assert rec.num_points3D() > 200
    rel = rec.image(init.image_id2).cam_from_world() * rec.image(init.image_id1).cam_from_world().inverse()
    assert _angle_deg(rel.translation, init.t) < 1.0
    models = continue_mapping(cache, manager, po)
    assert models[0].num_reg_images() == 4
    assert list(models[0].camera(1).params) == [300.0, 320.0, 240.0, -0.36]  # held during mapping


def _isolate(database, image_ids) -> None:
    """Delete every match and verified match between ``image_ids`` and the other images."""
    with pycolmap.Database.open(database) as d:
        others = [im.image_id for im in d.read_all_images() if im.image_id not in image_ids]
        for i in image_ids:
            for j in others:
                if d.exists_matches(i, j):
                    d.delete_matches(i, j)
                if d.exists_two_view_geometry(i, j):
                    d.delete_two_view_geometry(i, j)


@pytest.fixture(scope="module")
def isolated_pair_db(tmp_path_factory):
    """Six room images verified with the true camera, the best initial pair cut off from the other
    four: its seed has the pair's own tracks only, and no third image can register on them."""
    db = tmp_path_factory.mktemp("start_isolated") / "database.db"
    verified_room_database(db, [f"room_{i:02d}.jpg" for i in range(2, 8)], THREADS)
    best = start.choose_initial_pair(db)
    _isolate(db, (best.image_id1, best.image_id2))
    return db, best


def _options(db):
    with pycolmap.Database.open(db) as d:
        cams = d.read_all_cameras()
    return pipeline_options(THREADS, 0, ROOM / "images", cams, refine_intrinsics=False)


def _ids(pair) -> list:
    return [pair.image_id1, pair.image_id2]


def test_rank_initial_pairs_orders_by_bound_then_inliers(room_db):
    ranked = start.rank_initial_pairs(room_db, min_inliers=100)
    assert ranked and _ids(ranked[0]) == _ids(start.choose_initial_pair(room_db, min_inliers=100))
    assert len({tuple(_ids(p)) for p in ranked}) == len(ranked)
    keys = [(start.TRI_ANGLE_STEPS_DEG.index(p.min_tri_angle_deg), -p.num_inliers) for p in ranked]
    assert keys == sorted(keys)
    assert all(p.num_inliers >= 100 and p.tri_angle_deg >= p.min_tri_angle_deg for p in ranked)


def test_a_seed_that_cannot_grow_is_passed_over(isolated_pair_db, tmp_path):
    src, isolated = isolated_pair_db
    db = tmp_path / "database.db"
    shutil.copyfile(src, db)
    ranked = start.rank_initial_pairs(db)
    assert _ids(ranked[0]) == _ids(isolated)  # still the best pair by inliers and parallax
    po = _options(db)
    # Seeded as before, the best pair stays a model of its own two images.
    cache, manager = start.seed_reconstruction(db, isolated, po)
    stuck = [m for m in continue_mapping(cache, manager, po) if isolated.image_id1 in m.reg_image_ids()]
    assert [m.num_reg_images() for m in stuck] == [2]

    init, _, models, passed_over = start.map_from_a_seed_that_grows(db, ranked, po)
    assert _ids(init) != _ids(isolated)
    assert passed_over[0]["image_ids"] == _ids(isolated) and passed_over[0]["reason"] == "its model ended with 2 images"
    assert set(_ids(init)) <= set(models[0].reg_image_ids()) and models[0].num_reg_images() == 4
    with pycolmap.Database.open(src) as a, pycolmap.Database.open(db) as b:
        assert a.num_inlier_matches() == b.num_inlier_matches()  # mapping reads the database only


def test_when_no_seed_grows_the_first_mapping_is_kept(isolated_pair_db):
    src, isolated = isolated_pair_db
    po = _options(src)
    init, _, models, passed_over = start.map_from_a_seed_that_grows(src, [isolated], po)
    assert _ids(init) == _ids(isolated) and passed_over == []
    assert [sorted(m.reg_image_ids()) for m in models if isolated.image_id1 in m.reg_image_ids()] == \
        [sorted(_ids(isolated))]
    with pytest.raises(start.ReconstructionError, match="no initial pair"):
        start.map_from_a_seed_that_grows(src, [], po)
