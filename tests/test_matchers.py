"""The matchers and SIFT options (``--matcher``, ``--sequential-overlap``,
``--loop-detection``, ``--vocab-tree``, ``--gpu``, ``--max-image-size``,
``--max-num-features``): real runs on a few rendered courtyard views that check
which pairs really were matched (pair ids in the database), what lands in
``summary.json``, that a reused database keeps its matches, and the errors."""

import json
import re
import shutil
import sqlite3
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pycolmap
import pytest
from PIL import Image

from radialinit import cli
from radialinit import database as dbm
from radialinit.database import FeatureOptions
from radialinit.errors import ReconstructionError
from radialinit.pipeline import ReconstructOptions, reconstruct

COURTYARD = Path(__file__).resolve().parents[1] / "example_data" / "courtyard_equidistant" / "images"
NAMES = [f"courtyard_0{i}.jpg" for i in range(3, 8)]  # five consecutive views
THREADS = 2

dbm.quiet_colmap()


def _images(folder: Path, names=NAMES) -> Path:
    folder.mkdir(parents=True)
    for n in names:
        shutil.copyfile(COURTYARD / n, folder / n)
    return folder


def _pairs(database) -> set:
    """The matched pairs of a database, by image name."""
    con = sqlite3.connect(f"file:{database}?mode=ro", uri=True)
    try:
        names = dict(con.execute("SELECT image_id, name FROM images"))
        pair_ids = [r[0] for r in con.execute("SELECT pair_id FROM matches WHERE rows > 0")]
    finally:
        con.close()
    return {tuple(sorted(names[i] for i in pycolmap.pair_id_to_image_pair(p))) for p in pair_ids}


def _neighbours(names, steps=(1,)) -> set:
    names = sorted(names)
    return {(names[i], names[i + d]) for d in steps for i in range(len(names) - d)}


def _with_features(opts, **kw):
    return replace(opts, features=FeatureOptions(**kw))


@pytest.fixture(scope="module")
def sequential_run(tmp_path_factory):
    """``radialinit reconstruct --matcher sequential --sequential-overlap 1`` with SIFT options, as a user runs it."""
    root = tmp_path_factory.mktemp("seq")
    images = _images(root / "images", NAMES[:4])
    res = subprocess.run([sys.executable, "-m", "radialinit.cli", "reconstruct", images, root / "out",
                          "--threads", str(THREADS), "--matcher", "sequential", "--sequential-overlap", "1",
                          "--max-num-features", "3000", "--max-image-size", "480", "--quiet"],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    return images, root / "out"


def test_sequential_overlap_1_matches_only_neighbouring_frames(sequential_run):
    images, out = sequential_run
    assert _pairs(out / "database.db") == _neighbours(NAMES[:4])  # 3 of the 6 pairs
    with pycolmap.Database.open(out / "database.db") as db:
        counts = [db.num_keypoints_for_image(im.image_id) for im in db.read_all_images()]
    assert max(counts) <= 3000 and min(counts) > 500  # --max-num-features applied, still enough to match


def test_matcher_and_sift_options_land_in_summary(sequential_run):
    _, out = sequential_run
    s = json.loads((out / "summary.json").read_text())
    assert s["features"] == {
        "matcher": "sequential", "sequential_overlap": 1, "quadratic_overlap": True, "loop_detection": False,
        "vocab_tree": None, "gpu": False, "max_image_size": 480, "max_num_features": 3000,
        "num_images_extracted": 4, "matched": True, "num_matched_pairs": 3, "num_verified_pairs": 3,
        "matching_runtime_s": s["features"]["matching_runtime_s"],
    }
    assert 0 < s["features"]["matching_runtime_s"] < s["features_runtime_s"]
    assert s["num_registered_images"] == 4


def test_reused_database_keeps_its_matches_and_matches_one_without(sequential_run, tmp_path, caplog):
    images, out = sequential_run
    opts = ReconstructOptions(num_threads=THREADS, show_progress=False)
    with caplog.at_level("WARNING", logger="radialinit"):
        s = reconstruct(images, tmp_path / "kept", _with_features(opts, matcher="sequential", sequential_overlap=2),
                        database=out / "database.db")
    assert _pairs(tmp_path / "kept" / "database.db") == _neighbours(NAMES[:4])  # not matched again
    assert s["features"]["matched"] is False and s["features"]["num_matched_pairs"] == 3
    assert "the database has matches: they are kept, --matcher sequential" in caplog.text

    bare = tmp_path / "features_only.db"
    shutil.copyfile(out / "database.db", bare)
    with pycolmap.Database.open(bare) as db:
        db.clear_matches()
        db.clear_two_view_geometries()
    s = reconstruct(images, tmp_path / "matched", _with_features(opts, matcher="sequential", sequential_overlap=2),
                    database=bare)
    assert _pairs(tmp_path / "matched" / "database.db") == _neighbours(NAMES[:4], (1, 2))  # its matcher ran
    assert s["features"]["matched"] is True and s["features"]["num_images_extracted"] == 0


def _vocab_tree(database, path: Path) -> Path:
    """A small vocabulary tree trained on a database's own descriptors (none ships with pycolmap)."""
    with pycolmap.Database.open(database) as db:
        desc = np.concatenate([np.asarray(db.read_descriptors(im.image_id).data) for im in db.read_all_images()])
    tree = pycolmap.VisualIndex.create(128, 64)
    build = pycolmap.VisualIndex.BuildOptions()
    build.num_visual_words, build.num_iterations, build.num_rounds, build.num_threads = 256, 20, 1, THREADS
    tree.build(build, pycolmap.FeatureDescriptorsFloat(pycolmap.FeatureExtractorType.SIFT, desc.astype(np.float32)))
    tree.write(str(path))
    return path


def test_vocabtree_and_loop_detection_use_the_tree(sequential_run, tmp_path):
    images, out = sequential_run
    tree = _vocab_tree(out / "database.db", tmp_path / "tree.bin")
    bare = tmp_path / "bare.db"
    shutil.copyfile(out / "database.db", bare)
    with pycolmap.Database.open(bare) as db:
        db.clear_matches()
        db.clear_two_view_geometries()
    loops = tmp_path / "loops.db"
    shutil.copyfile(bare, loops)
    dbm.match_features(loops, THREADS, 0, features=FeatureOptions(matcher="sequential", sequential_overlap=1,
                                                                  loop_detection=True, vocab_tree=tree))
    found = _pairs(loops)
    assert found > _neighbours(NAMES[:4])  # the first frame's loop query adds non-neighbours
    assert all(NAMES[0] in p for p in found - _neighbours(NAMES[:4]))
    info = dbm.match_features(bare, THREADS, 0, features=FeatureOptions(matcher="vocabtree", vocab_tree=tree))
    assert info["num_matched_pairs"] == len(_pairs(bare)) > 0



def test_a_file_that_is_no_vocabulary_tree_is_refused_before_matching(tmp_path, capsys):
    # pycolmap reads the tree in a worker thread, where its error aborts the process: it must not get there
    junk = tmp_path / "junk.bin"
    junk.write_bytes(b"not a vocabulary tree")
    with pytest.raises(ValueError, match=r"--vocab-tree\) .*junk.bin is not a vocabulary tree that pycolmap .* "
                                         r"can read: .*Failed to read faiss index"):
        FeatureOptions(matcher="vocabtree", vocab_tree=junk).check()
    with pytest.raises(SystemExit):
        cli.main(["reconstruct", str(tmp_path / "images"), str(tmp_path / "out"), "--matcher", "sequential",
                  "--loop-detection", "--vocab-tree", str(junk)])
    assert "is not a vocabulary tree" in capsys.readouterr().err


def _gps_images(folder: Path, arcsec_apart: float) -> Path:
    """The views with EXIF GPS positions on a north-south line, ``arcsec_apart`` of latitude apart."""
    folder.mkdir()
    for k, n in enumerate(NAMES[:4]):
        exif = Image.Exif()
        exif[0x8825] = {1: "N", 2: (47.0, 22.0, 10.0 + k * arcsec_apart), 3: "E", 4: (8.0, 32.0, 5.0), 6: 400.0}
        Image.open(COURTYARD / n).save(folder / n, quality=95, exif=exif)
    return folder


def test_spatial_matches_images_near_each_other_by_gps(tmp_path):
    images = _gps_images(tmp_path / "gps", 2.0)  # 62 m apart: only neighbours are within pycolmap's 100 m
    db = tmp_path / "spatial.db"
    info = dbm.extract_and_match(db, images, NAMES[:4], num_threads=THREADS, features=FeatureOptions(matcher="spatial"))
    assert _pairs(db) == _neighbours(NAMES[:4])
    assert info["matcher"] == "spatial" and info["num_matched_pairs"] == 3


def test_spatial_without_position_priors_is_refused_before_writing(tmp_path):
    images = _images(tmp_path / "images", NAMES[:2])
    out = tmp_path / "out"
    with pytest.raises(ReconstructionError, match="--matcher spatial needs position priors .*none of the images"):
        reconstruct(images, out, ReconstructOptions(num_threads=THREADS, show_progress=False,
                                                    features=FeatureOptions(matcher="spatial")))
    assert not out.exists()


@pytest.mark.parametrize("args, message", [
    (["--matcher", "nearest"], "argument --matcher: invalid choice: 'nearest'"),
    (["--matcher", "vocabtree"], r"matcher 'vocabtree' needs a vocabulary tree file: give vocab_tree \(--vocab-tree PATH\)"),
    (["--matcher", "sequential", "--loop-detection"], r"loop_detection \(--loop-detection\) needs a vocabulary tree"),
    (["--matcher", "vocabtree", "--vocab-tree", "missing.bin"], r"--vocab-tree\) missing.bin is not a file"),
    (["--max-num-features", "0"], r"max_num_features \(--max-num-features\) must be a positive integer, got 0"),
    (["--max-image-size", "-5"], r"max_image_size \(--max-image-size\) must be a positive integer, got -5"),
    (["--sequential-overlap", "3"], r"sequential_overlap \(--sequential-overlap\) applies to matcher 'sequential' only"),
    (["--matcher", "sequential", "--sequential-overlap", "0"], "must be a positive integer, got 0"),
])
def test_bad_matching_options_are_clear_errors(tmp_path, capsys, args, message):
    with pytest.raises(SystemExit) as e:
        cli.main(["reconstruct", str(tmp_path / "images"), str(tmp_path / "out"), *args])
    assert e.value.code == 2
    assert re.search(message, capsys.readouterr().err)
    assert not (tmp_path / "out").exists()


@pytest.mark.skipif(pycolmap.has_cuda, reason="this pycolmap has CUDA: --gpu is allowed")
def test_gpu_without_cuda_is_an_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["reconstruct", str(tmp_path / "images"), str(tmp_path / "out"), "--gpu"])
    assert e.value.code == 2
    assert "--gpu): this pycolmap was built without CUDA (pycolmap.has_cuda is False)" in capsys.readouterr().err
    with pytest.raises(ValueError, match="without CUDA"):
        ReconstructOptions(features=FeatureOptions(gpu=True)).check()


def test_expected_pairs_follow_pycolmaps_pairing():
    names = [f"cam{c}/frame_{f:02d}.jpg" for c in range(4) for f in range(10)]
    assert dbm.expected_pairs(names, FeatureOptions()) == 780
    # quadratic overlap 3: i+1, i+2, i+4 over the 40 names in order
    assert dbm.expected_pairs(names, FeatureOptions(matcher="sequential", sequential_overlap=3)) == 39 + 38 + 36
    assert dbm.expected_pairs(names[:3], FeatureOptions(matcher="sequential")) == 3  # never more than every pair


@pytest.mark.parametrize("command", ["reconstruct", "compare"])
def test_help_explains_the_matching_options(capsys, command):
    with pytest.raises(SystemExit):
        cli.main([command, "--help"])
    text = capsys.readouterr().out
    for opt in ("--matcher", "--sequential-overlap", "--loop-detection", "--vocab-tree", "--gpu",
                "--max-image-size", "--max-num-features"):
        assert opt in text, opt
    flat = " ".join(text.split())  # argparse wraps the help
    assert "order of the image names" in flat and "i+1, i+2, i+4" in flat
