"""The ``radialinit`` command: help, a real run, data safety, failure modes
and a real SIGINT / SIGTERM interrupt (each run in a subprocess)."""

import hashlib
import json
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pycolmap
import pytest

from radialinit import cli

EXAMPLE = Path(__file__).resolve().parents[1] / "example_data"
COURTYARD = EXAMPLE / "courtyard_equidistant"
SHORT = ["courtyard_03.jpg", "courtyard_04.jpg", "courtyard_05.jpg"]


def _cmd(*args):
    return [sys.executable, "-m", "radialinit.cli", *map(str, args)]


def _run(*args, timeout=300):
    return subprocess.run(_cmd(*args), capture_output=True, text=True, timeout=timeout)


def _digest(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): (hashlib.sha256(p.read_bytes()).hexdigest(), p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _copy_images(names, dst: Path) -> Path:
    dst.mkdir(parents=True)
    for n in names:
        shutil.copyfile(COURTYARD / "images" / n, dst / n)
    return dst


def _one_line_error(res):
    assert res.returncode != 0
    assert "Traceback" not in res.stderr
    lines = [line for line in res.stderr.splitlines() if line.startswith("radialinit: error:")]
    assert len(lines) == 1, res.stderr
    return lines[0]


def test_help_explains_every_option(capsys):
    for command, options in [
        ("reconstruct", ["--init", "--camera-mode", "--database", "--focal-prior", "--threads", "--seed",
                         "--verbose", "--quiet", "--debug"]),
        ("compare", ["--ground-truth", "--camera-mode", "--database", "--threads", "--seed"]),
    ]:
        with pytest.raises(SystemExit) as e:
            cli.main([command, "--help"])
        assert e.value.code == 0
        text = capsys.readouterr().out
        for opt in options:
            assert opt in text, (command, opt)
        assert "IMAGE_DIR" in text and "OUTPUT_DIR" in text


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """One real reconstruction of three fisheye views."""
    root = tmp_path_factory.mktemp("cli")
    images = _copy_images(SHORT, root / "images")
    before = _digest(images)
    res = _run("reconstruct", images, root / "out", "--threads", "2", "--quiet")
    return root, images, before, res


def test_reconstruct_writes_model_summary_and_leaves_images_untouched(short_run):
    root, images, before, res = short_run
    assert res.returncode == 0, res.stderr
    out = root / "out"
    assert _digest(images) == before
    assert (out / "database.db").is_file()
    assert not (out / "INCOMPLETE").exists() and not (out / ".staging").exists()
    summary = json.loads((out / "summary.json").read_text())
    for key in ("num_images", "num_registered_images", "num_points3D", "mean_reprojection_error_px",
                "mean_track_length", "cameras", "init", "runtime_s"):
        assert key in summary
    assert summary["num_images"] == 3 and summary["num_registered_images"] == 3
    assert summary["init"]["fallback"] is None and len(summary["init"]["initial_pair"]["pair"]) == 2
    assert summary["cameras"][0]["model"] == "SIMPLE_DIVISION"
    rec = pycolmap.Reconstruction(str(out / "sparse" / "0"))
    assert rec.num_reg_images() == 3 and rec.num_points3D() == summary["num_points3D"]


def test_given_database_is_copied_not_changed(short_run, tmp_path):
    root, images, _, res = short_run
    assert res.returncode == 0
    given = tmp_path / "given.db"
    shutil.copyfile(root / "out" / "database.db", given)
    digest = hashlib.sha256(given.read_bytes()).hexdigest()
    res = _run("reconstruct", images, tmp_path / "out", "--database", given, "--threads", "2", "--quiet")
    assert res.returncode == 0, res.stderr
    assert hashlib.sha256(given.read_bytes()).hexdigest() == digest
    assert (tmp_path / "out" / "database.db").is_file()
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["num_registered_images"] == 3


def test_per_image_cameras_use_two_lambdas(short_run, tmp_path):
    _, images, _, _ = short_run
    res = _run("reconstruct", images, tmp_path / "out", "--camera-mode", "per-image", "--threads", "2", "--quiet")
    assert res.returncode == 0, res.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert len(summary["cameras"]) == 3 and summary["init"]["fallback"] is None
    assert summary["num_registered_images"] == 3
    # Every camera its own λ, from the two cross-camera pairs it is in.
    # Division fit of the lens: lambda_n = -0.3834 (320 / 294.56)^2 = -0.4525.
    calibration = summary["init"]["calibration"]
    assert len(calibration) == 3
    for cal in calibration.values():
        assert cal["lambda_n"] == pytest.approx(-0.4525, abs=0.08) and cal["num_lambda_pairs"] == 2


def test_compare_writes_the_report(short_run, tmp_path):
    _, images, _, _ = short_run
    out = tmp_path / "cmp"
    res = _run("compare", images, out, "--ground-truth", COURTYARD / "ground_truth", "--threads", "2", "--quiet")
    assert res.returncode == 0, res.stderr
    report = json.loads((out / "report.json").read_text())
    assert set(report["methods"]) == {"radial", "colmap", "colmap-division"}
    ours = report["methods"]["radial"]
    assert ours["ray_angle_error_deg_mean"] < 1.0 and ours["num_registered_images"] == 3
    page = (out / "report.html").read_text()
    assert "<table>" in page and page.count("data:image/png;base64,") == 3
    for name in report["methods"]:
        assert (out / name / "summary.json").is_file()
    res = _run("compare", images, tmp_path / "cmp2", "--ground-truth", tmp_path / "nowhere", "--quiet")
    assert "is not a COLMAP model folder" in _one_line_error(res)


def _noise_images(folder: Path, sizes):
    folder.mkdir(parents=True, exist_ok=True)
    for i, (w, h) in enumerate(sizes):
        img = cv2.GaussianBlur((np.random.default_rng(i).random((h, w)) * 255).astype(np.uint8), (0, 0), 1.5)
        cv2.imwrite(str(folder / f"noise_{i}.png"), img)


@pytest.mark.parametrize("case, message", [
    ("missing", "does not exist"),
    ("empty", "no images"),
    ("corrupt", "cannot read image"),
    ("mixed", "different sizes"),
    ("unmatched", "no image pair (has enough verified matches|could initialise a model)"),
    ("database", "database .* does not exist"),
])
def test_failures_give_one_line_and_nonzero_exit(case, message, tmp_path):
    images = tmp_path / "images"
    extra = []
    if case == "empty":
        images.mkdir()
    elif case == "corrupt":
        _copy_images(SHORT[:2], images)
        (images / "broken.jpg").write_bytes(b"\xff\xd8\xff\xe0 truncated")
    elif case == "mixed":
        _copy_images(SHORT[:2], images)
        _noise_images(images, [(320, 240)])
    elif case == "unmatched":
        _noise_images(images, [(320, 240), (320, 240)])
    elif case == "database":
        _copy_images(SHORT[:2], images)
        extra = ["--database", tmp_path / "nope.db"]
    res = _run("reconstruct", images, tmp_path / "out", "--threads", "2", "--quiet", *extra)
    line = _one_line_error(res)
    assert re.search(message, line), line
    assert not (tmp_path / "out" / "summary.json").exists()


def test_bad_arguments_exit_with_usage(tmp_path):
    for args in (["--threads", "0"], ["--seed", "-1"], ["--focal-prior", "-5"], ["--init", "magic"]):
        res = _run("reconstruct", tmp_path, tmp_path / "out", *args)
        assert res.returncode == 2 and "usage:" in res.stderr and "Traceback" not in res.stderr, args


def test_debug_shows_the_traceback(tmp_path):
    res = _run("reconstruct", tmp_path / "missing", tmp_path / "out", "--debug")
    assert res.returncode != 0 and "Traceback" in res.stderr and "does not exist" in res.stderr


def _interrupt_during(args, trigger: str, sig, timeout=300):
    """Start the command, send ``sig`` as soon as stderr shows ``trigger``."""
    proc = subprocess.Popen(_cmd(*args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = []
    deadline = time.monotonic() + timeout
    for line in proc.stderr:
        seen.append(line)
        if trigger in line:
            proc.send_signal(sig)
            break
        assert time.monotonic() < deadline, "".join(seen)
    rest = proc.communicate(timeout=60)[1]
    return proc.returncode, "".join(seen) + rest


@pytest.mark.parametrize("sig, trigger", [(signal.SIGINT, "incremental mapping"),
                                          (signal.SIGTERM, "extracting and matching")])
def test_interrupt_leaves_input_untouched_and_output_marked_then_rerun_completes(sig, trigger, tmp_path):
    images = _copy_images([f"courtyard_{i:02d}.jpg" for i in range(2, 8)], tmp_path / "images")
    before = _digest(images)
    out = tmp_path / "out"
    args = ["reconstruct", images, out, "--threads", "2"]
    code, err = _interrupt_during(args, trigger, sig)
    assert code == 128 + sig, err
    assert "interrupted" in err and "Traceback" not in err
    assert _digest(images) == before
    assert (out / "INCOMPLETE").exists()
    assert not (out / "summary.json").exists() and not (out / "sparse").exists()
    res = _run(*args, "--quiet")
    assert res.returncode == 0, res.stderr
    assert not (out / "INCOMPLETE").exists() and not (out / ".staging").exists()
    assert json.loads((out / "summary.json").read_text())["num_registered_images"] >= 5
    assert _digest(images) == before
