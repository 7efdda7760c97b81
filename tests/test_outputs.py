"""Outputs: the staged, atomic output folder."""

import json
import os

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
