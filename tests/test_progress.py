"""Progress bars of the long phases: the totals they show and that they never
overshoot, read from what tqdm really printed during a real run, and the
database bar against rows written by pycolmap while it polls."""

import re
import shutil
import sqlite3
import time
from pathlib import Path

import numpy as np
import pycolmap
import pytest

from radialinit import database as dbm
from radialinit import progress
from radialinit.database import FeatureOptions
from radialinit.pipeline import ReconstructOptions, reconstruct

COURTYARD = Path(__file__).resolve().parents[1] / "example_data" / "courtyard_equidistant" / "images"
NAMES = [f"courtyard_0{i}.jpg" for i in range(3, 7)]
THREADS = 2

dbm.quiet_colmap()

_BAR = re.compile(r"([a-z][a-z ()-]*): +\d+%\|[^|]*\| (\d+)/(\d+)")


def _bars(text: str) -> dict:
    """Every ``n/total`` that tqdm printed, per bar label, in order."""
    shown: dict = {}
    for desc, n, total in _BAR.findall(text.replace("\r", "\n")):
        shown.setdefault(desc.strip(), []).append((int(n), int(total)))
    return shown


@pytest.fixture
def images(tmp_path):
    folder = tmp_path / "images"
    folder.mkdir()
    for n in NAMES:
        shutil.copyfile(COURTYARD / n, folder / n)
    return folder


def test_every_long_phase_has_a_bar_with_the_right_total_that_never_overshoots(images, tmp_path, capsys):
    s = reconstruct(images, tmp_path / "out", ReconstructOptions(num_threads=THREADS, show_progress=True))
    err = capsys.readouterr().err
    bars = _bars(err)
    assert bars["extracting features"][-1] == (4, 4)
    assert bars["matching (exhaustive)"][-1] == (6, 6)  # every pair of 4 images
    assert bars["re-verifying pairs"][-1] == (6, 6)
    assert "registering images" in bars and "profiling pairs" in bars
    for label, shown in bars.items():
        assert all(0 <= n <= total for n, total in shown), (label, shown)
    assert bars["registering images"][-1][1] == s["num_images"]
    assert "global refinement (bundle adjustment): 00:" in err  # the elapsed-time spinner


def test_sequential_bar_total_is_the_number_of_pairs_pycolmap_matches(images, tmp_path, capsys):
    db = tmp_path / "seq.db"
    features = FeatureOptions(matcher="sequential", sequential_overlap=2)  # i+1, i+2: 3 + 2 pairs
    info = dbm.extract_and_match(db, images, NAMES, num_threads=THREADS, features=features, show_progress=True)
    shown = _bars(capsys.readouterr().err)["matching (sequential)"]
    assert dbm.expected_pairs(NAMES, features) == info["num_matched_pairs"] == 5
    assert shown[0][1] == 5 and shown[-1] == (5, 5)


def test_quiet_runs_print_no_bar(images, tmp_path, capsys):
    dbm.extract_and_match(tmp_path / "q.db", images, NAMES[:2], num_threads=THREADS, show_progress=False)
    assert _bars(capsys.readouterr().err) == {}


def test_database_bar_counts_rows_written_meanwhile_and_ends_at_the_true_count(images, tmp_path, capsys):
    db = tmp_path / "rows.db"
    pycolmap.Database.open(db).close()
    pycolmap.import_images(db, images, image_names=NAMES)
    kp = np.zeros((5, 2), dtype=np.float32)
    with pycolmap.Database.open(db) as writer:
        ids = [im.image_id for im in writer.read_all_images()]
        with progress.DatabaseBar(db, "keypoints", 2, "writing", "img", show=True) as bar:  # 2: a low estimate
            for image_id in ids:
                writer.write_keypoints(image_id, kp)
                time.sleep(1.5 * progress.POLL_INTERVAL_S)  # the poller sees each row
    assert all(n <= total for n, total in bar.shown)
    assert (2, 2) in bar.shown[:-1]  # held at the estimate while more rows came
    assert bar.shown[-1] == (4, 4)  # and ended at the rows really written
    assert "writing" in capsys.readouterr().err
    with pytest.raises(ValueError, match="table must be"):
        progress.DatabaseBar(db, "images", 1, "x", "x", show=False)


def test_database_bar_does_not_read_a_database_outside_wal_mode(tmp_path, capsys):
    # A reader's lock on a rollback-journal database could make the writer's commit fail: no reading then.
    db = tmp_path / "rollback.db"
    con = sqlite3.connect(db)
    con.execute("CREATE TABLE keypoints (image_id INTEGER)")
    con.commit()
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "delete"
    with progress.DatabaseBar(db, "keypoints", 3, "rollback", "img", show=True) as bar:
        con.execute("INSERT INTO keypoints VALUES (1)")
        con.commit()
        time.sleep(1.5 * progress.POLL_INTERVAL_S)
        assert bar.shown == []  # nothing was read
    con.close()
    assert bar.shown == [(3, 3)]  # the phase ended: shown complete
