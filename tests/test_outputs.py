"""Outputs: the staged, atomic output folder."""

import json

import pytest

from radialinit import outputs

def test_staged_output_publishes_on_success_and_marks_failure(tmp_path):
    out = tmp_path / "out"
    with outputs.staged_output(out) as stage:
        assert (out / outputs.INCOMPLETE_MARKER).exists()
        (stage / "summary.json").write_text("{}")
        (stage / "sparse").mkdir()
    assert (out / "summary.json").exists() and (out / "sparse").is_dir()
    assert not (out / outputs.INCOMPLETE_MARKER).exists() and not (out / outputs.STAGING_DIR).exists()
    with pytest.raises(RuntimeError):
        with outputs.staged_output(out) as stage:
            (stage / "summary.json").write_text('{"new": 1}')
            raise RuntimeError("boom")
    assert (out / outputs.INCOMPLETE_MARKER).exists()
    assert json.loads((out / "summary.json").read_text()) == {}  # the old result is not half-replaced
    with outputs.staged_output(out) as stage:  # a rerun restarts cleanly
        (stage / "summary.json").write_text('{"again": 1}')
    assert json.loads((out / "summary.json").read_text()) == {"again": 1}
    assert not (out / outputs.INCOMPLETE_MARKER).exists()
