"""Outputs: the staged, atomic output folder."""

import json
import os
import re

import pytest

from radialinit import outputs
from radialinit.errors import ReconstructionError

def test_staged_output_publishes_on_success_and_marks_failure(tmp_path):
    out = tmp_path / "out"
    with outputs.staged_output(out) as stage:
        assert (out / outputs.INCOMPLETE_MARKER).exists()
        (stage / "summary.json").write_text("{}")
        (stage / "sparse").mkdir()
    assert (out / "summary.json").exists() and (out / "sparse").is_dir()
    assert not (out / outputs.INCOMPLETE_MARKER).exists() and not (out / outputs.STAGING_DIR).exists()
    with pytest.raises(RuntimeError, match="boom"):
        with outputs.staged_output(out, overwrite=True) as stage:
            (stage / "summary.json").write_text('{"new": 1}')
            raise RuntimeError("boom")
    assert (out / outputs.INCOMPLETE_MARKER).exists()
    assert json.loads((out / "summary.json").read_text()) == {}  # the old result is not half-replaced
    with outputs.staged_output(out) as stage:  # a rerun restarts cleanly
        (stage / "summary.json").write_text('{"again": 1}')
    assert json.loads((out / "summary.json").read_text()) == {"again": 1}
    assert not (out / outputs.INCOMPLETE_MARKER).exists()


def _run(out, names, overwrite=False):
    with outputs.staged_output(out, overwrite=overwrite) as stage:
        for name in names:
            if name.endswith((".json", ".html", ".db")):
                (stage / name).write_text(name)
            else:
                (stage / name / "0").mkdir(parents=True)


def _tree(folder):
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))


def test_another_run_is_refused_without_overwrite_and_replaced_entirely_with_it(tmp_path):
    out = tmp_path / "out"
    _run(out, ["database.db", "sparse", "summary.json"])  # a reconstruct
    (out / "notes.txt").write_text("mine")
    before = _tree(out)
    with pytest.raises(ReconstructionError, match="holds another run .*--overwrite"):
        _run(out, ["database.db", "radial", "report.json"])
    assert _tree(out) == before  # nothing created, nothing changed
    _run(out, ["database.db", "radial", "colmap", "report.json", "report.html"], overwrite=True)  # a compare
    assert sorted(p.name for p in out.iterdir()) == ["colmap", "database.db", "notes.txt", "radial", "report.html",
                                                     "report.json"]  # no stale sparse/ or summary.json
    assert (out / "notes.txt").read_text() == "mine"  # not a run's entry: left alone
    _run(out, ["database.db", "sparse", "summary.json"], overwrite=True)
    assert sorted(p.name for p in out.iterdir()) == ["database.db", "notes.txt", "sparse", "summary.json"]


def test_an_incomplete_run_is_replaced_without_overwrite(tmp_path):
    out = tmp_path / "out"
    _run(out, ["database.db", "radial", "report.json"])
    with pytest.raises(KeyboardInterrupt):
        with outputs.staged_output(out, overwrite=True):
            raise KeyboardInterrupt
    assert (out / outputs.INCOMPLETE_MARKER).exists()
    _run(out, ["database.db", "sparse", "summary.json"])  # the rerun: no --overwrite needed
    assert sorted(p.name for p in out.iterdir()) == ["database.db", "sparse", "summary.json"]


def test_an_empty_or_unrelated_folder_is_used(tmp_path):
    (tmp_path / "photos.txt").write_text("x")
    _run(tmp_path, ["database.db", "sparse", "summary.json"])
    assert (tmp_path / "summary.json").exists() and (tmp_path / "photos.txt").exists()


@pytest.mark.parametrize("make, target, message", [
    (lambda t: (t / "out").write_text("x"), "out", "OUTPUT_DIR .*out is a file, not a folder"),
    (lambda t: (t / "file").write_text("x"), "file/out", "cannot create OUTPUT_DIR .*file/out: .*file is a file"),
    (lambda t: (t / "out").symlink_to(t / "gone"), "out", "broken symbolic link"),
    (lambda t: (t / "link").symlink_to(t / "gone"), "link/out", "cannot create .*link is a broken symbolic link"),
])
def test_unusable_output_dir_is_named_before_anything_is_created(tmp_path, make, target, message):
    make(tmp_path)
    before = _tree(tmp_path)
    with pytest.raises(ReconstructionError, match=message):
        _run(tmp_path / target, ["summary.json"])
    assert _tree(tmp_path) == before


def test_unwritable_output_dir_names_the_path(tmp_path, monkeypatch):
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: False if str(p) == str(tmp_path) else real(p, mode))
    with pytest.raises(ReconstructionError, match=f"cannot create OUTPUT_DIR .*: no write permission on {tmp_path}"):
        outputs.check_output_dir(tmp_path / "a" / "out")
    with pytest.raises(ReconstructionError, match=f"cannot write to OUTPUT_DIR {tmp_path}: no write permission"):
        outputs.check_output_dir(tmp_path)
    assert not (tmp_path / "a").exists()


def test_a_failing_mkdir_is_reported_with_its_path(tmp_path, monkeypatch):
    def refuse(self, *a, **k):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(type(tmp_path), "mkdir", refuse)
    with pytest.raises(ReconstructionError, match=r"cannot write to OUTPUT_DIR .*out: Permission denied \(.*out\)"):
        _run(tmp_path / "out", ["summary.json"])


def test_inputs_inside_the_entries_a_run_replaces_are_refused(tmp_path):
    out = tmp_path / "out"
    _run(out, ["database.db", "sparse", "summary.json"])
    with pytest.raises(ReconstructionError, match="--database .*database.db lies inside database.db"):
        outputs.check_output_dir(out, True, [("IMAGE_DIR", tmp_path / "images"), ("--database", out / "database.db")])
    with pytest.raises(ReconstructionError, match="IMAGE_DIR .* lies inside sparse"):
        outputs.check_output_dir(out, True, [("IMAGE_DIR", out / "sparse" / "0")])
    outputs.check_output_dir(out, True, [("IMAGE_DIR", tmp_path / "images"), ("--database", None)])


# ------------------------------------------------- summary.json and compare's folders (real runs)

from pathlib import Path  # noqa: E402
import shutil  # noqa: E402

EXAMPLE_IMAGES = Path(__file__).resolve().parents[1] / "example_data" / "courtyard_equidistant" / "images"
SHORT = ["courtyard_03.jpg", "courtyard_04.jpg", "courtyard_05.jpg"]


@pytest.fixture(scope="module")
def short_images(tmp_path_factory):
    images = tmp_path_factory.mktemp("images")
    for n in SHORT:
        shutil.copyfile(EXAMPLE_IMAGES / n, images / n)
    return images


def _check_cameras(summary, ours: bool):
    for cam in summary["cameras"]:
        assert list(cam["params"]) == ["f", "cx", "cy", "k"]  # named by the model
        assert cam["num_images"] == summary["num_registered_images"]
        assert cam["focal_prior_used_for_verification"] is ours
        assert isinstance(cam["has_prior_focal_length"], bool)


def test_reconstruct_summary_has_features_runtime_and_named_params(short_images, tmp_path, caplog):
    from radialinit.pipeline import ReconstructOptions, reconstruct

    out = tmp_path / "out"
    with caplog.at_level("INFO", logger="radialinit"):
        s = reconstruct(short_images, out, ReconstructOptions(num_threads=2, show_progress=False))
    log = caplog.text  # every COLMAP phase says what it did (pycolmap gives them no progress callback)
    assert re.search(r"feature extraction done in [\d.]+ s: \d+ keypoints in 3 images", log)
    assert re.search(r"matching done in [\d.]+ s: 3 matched pairs, 3 verified", log)
    assert re.search(r"verification done in [\d.]+ s: 3 of 3 matched pairs verified", log)
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk == json.loads(json.dumps(s))
    assert 0 < on_disk["features_runtime_s"] < on_disk["runtime_s"]
    assert on_disk["init"]["fallback"] is None
    _check_cameras(on_disk, ours=True)


def test_compare_keeps_one_database_and_names_the_ground_truth_path(short_images, tmp_path):
    from radialinit.pipeline import ReconstructOptions, compare

    out = tmp_path / "cmp"
    gt = EXAMPLE_IMAGES.parent / "ground_truth"
    rep = compare(short_images, out, ReconstructOptions(num_threads=2, show_progress=False), ground_truth=gt)
    assert rep["ground_truth"] == str(gt)
    assert (out / "database.db").is_file()
    assert sorted(p.name for p in out.rglob("*.db*")) == ["database.db"]  # no per-method working copies
    for method in ("radial", "colmap", "colmap-division"):
        s = json.loads((out / method / "summary.json").read_text())
        assert 0 < s["features_runtime_s"] < s["runtime_s"]
        _check_cameras(s, ours=method == "radial" and s["init"]["fallback"] is None)
    page = (out / "report.html").read_text()
    assert "Reconstruction(" not in page and str(gt) in page

