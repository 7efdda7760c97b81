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

import sqlite3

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
                         "--verbose", "--quiet", "--debug", "--overwrite", "--skip-unreadable"]),
        ("compare", ["--ground-truth", "--camera-mode", "--database", "--threads", "--seed", "--overwrite",
                     "--skip-unreadable"]),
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
    """One real reconstruction of three fisheye views (with its log)."""
    root = tmp_path_factory.mktemp("cli")
    images = _copy_images(SHORT, root / "images")
    before = _digest(images)
    res = _run("reconstruct", images, root / "out", "--threads", "2")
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
    assert sorted(p.name for p in tmp_path.iterdir()) == ["given.db", "out"]  # no -shm / -wal left beside it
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
    assert ours["ray_angle_error_deg_mean"] < 0.3 and ours["num_registered_images"] == 3
    # three views do not determine the principal point: freed, it wanders 9 px off (2.1 deg)
    pp = json.loads((out / "radial" / "summary.json").read_text())["init"]["principal_point_refinement"]
    assert pp["mode"] == "auto" and pp["candidates"] == [1] and pp["freed"] == []
    page = (out / "report.html").read_text()
    assert "<table>" in page and page.count("data:image/png;base64,") == 4
    for name in report["methods"]:
        assert (out / name / "summary.json").is_file()
    res = _run("compare", images, tmp_path / "cmp2", "--ground-truth", tmp_path / "nowhere", "--quiet")
    assert "is not a COLMAP model folder" in _one_line_error(res)


def test_robust_refinement_is_automatic_and_can_be_forced(short_run, tmp_path):
    root, images, _, res = short_run
    assert res.returncode == 0, res.stderr
    auto = json.loads((root / "out" / "summary.json").read_text())["init"]
    assert auto["robust_refinement"] is False and auto["num_points_outside_the_bound_at_a_robust_optimum"] == 0
    res = _run("reconstruct", images, tmp_path / "forced", "--threads", "2", "--quiet", "--robust-refinement")
    assert res.returncode == 0, res.stderr
    forced = json.loads((tmp_path / "forced" / "summary.json").read_text())
    assert forced["init"]["robust_refinement"] is True
    assert forced["cameras"][0]["params"] != json.loads((root / "out" / "summary.json").read_text())["cameras"][0]["params"]


def test_log_names_images_and_ends_with_the_calibrated_camera(short_run):
    _, _, _, res = short_run
    assert res.returncode == 0, res.stderr
    lines = [line.strip() for line in re.split(r"[\r\n]+", res.stderr) if line.strip() and "%|" not in line]
    initial = r"initial pair courtyard_0\d\.jpg / courtyard_0\d\.jpg: \d+ inliers, .*"
    assert any(re.fullmatch(initial, ln) for ln in lines)
    assert not any(re.search(r"\bimage \d|\bpair \(\d|image_id", ln) for ln in lines), lines
    # The last line: the camera, by its images, with model, f, principal point, k and lambda_n.
    camera = (r"camera 1 \(3 images: courtyard_03\.jpg … courtyard_05\.jpg\): SIMPLE_DIVISION 640x480: "
              r"f \d+\.\d px, principal point \(\d+\.\d, \d+\.\d\), k -0\.\d+, lambda_n -0\.\d+")
    assert re.fullmatch(camera, lines[-1]), lines[-1]
    assert lines[-2].startswith("radial: 3/3 images registered")


def test_rerun_into_a_finished_run_is_refused_without_overwrite(short_run):
    root, images, _, res = short_run
    assert res.returncode == 0
    before = _digest(root / "out")
    res = _run("reconstruct", images, root / "out", "--threads", "2", "--quiet")
    line = _one_line_error(res)
    assert re.search(r"OUTPUT_DIR .*out holds another run \(summary.json, sparse, database.db\); .*--overwrite", line)
    assert _digest(root / "out") == before and not (root / "out" / "INCOMPLETE").exists()


def test_compare_over_an_old_reconstruct_replaces_it_entirely(short_run, tmp_path):
    root, images, _, _ = short_run
    out = tmp_path / "out"
    shutil.copytree(root / "out", out)
    res = _run("compare", images, out, "--threads", "2", "--quiet", "--overwrite")
    assert res.returncode == 0, res.stderr
    assert sorted(p.name for p in out.iterdir()) == ["colmap", "colmap-division", "database.db", "radial",
                                                     "report.html", "report.json"]  # no stale sparse/, summary.json


def test_ground_truth_of_another_scene_is_refused(short_run, tmp_path):
    _, images, _, _ = short_run
    res = _run("compare", images, tmp_path / "cmp", "--ground-truth", EXAMPLE / "room_division" / "ground_truth",
               "--threads", "2", "--quiet")
    line = _one_line_error(res)
    assert re.search(r"ground truth .*room_division.ground_truth is not of these images: none of its \d+ image "
                     r"names \(room_00.jpg, .*\) is one of the 3 images \(courtyard_03.jpg", line), line
    assert not (tmp_path / "cmp").exists()


def test_database_of_other_images_is_refused_naming_the_mismatch(short_run, tmp_path):
    root, _, _, _ = short_run
    images = tmp_path / "room"
    images.mkdir()
    for name in ("room_03.jpg", "room_04.jpg"):
        shutil.copyfile(EXAMPLE / "room_division" / "images" / name, images / name)
    res = _run("reconstruct", images, tmp_path / "out", "--database", root / "out" / "database.db", "--threads", "2",
               "--quiet")
    line = _one_line_error(res)
    assert re.search(r"database .*database.db does not belong to the images in .*room: 3 of its 3 images are not in "
                     r"the folder \(courtyard_03.jpg, courtyard_04.jpg, courtyard_05.jpg\); 2 images of the folder "
                     r"are not in it \(room_03.jpg, room_04.jpg\)", line), line
    assert not (tmp_path / "out").exists()


def test_database_with_features_but_no_matches_is_matched_not_discarded(short_run, tmp_path):
    root, images, _, _ = short_run
    given = tmp_path / "features_only.db"
    shutil.copyfile(root / "out" / "database.db", given)
    with pycolmap.Database.open(given) as db:
        db.clear_two_view_geometries()
        db.clear_matches()
        keypoints = db.read_keypoints(1)
    digest = hashlib.sha256(given.read_bytes()).hexdigest()
    res = _run("reconstruct", images, tmp_path / "out", "--database", given, "--threads", "2")
    assert res.returncode == 0, res.stderr
    assert "has no matches: matching its images (exhaustive)" in res.stderr
    assert "extracting and matching features" not in res.stderr  # the features were kept
    assert hashlib.sha256(given.read_bytes()).hexdigest() == digest
    with pycolmap.Database.open(tmp_path / "out" / "database.db") as db:
        np.testing.assert_array_equal(db.read_keypoints(1), keypoints)
        assert db.num_matched_image_pairs() == 3
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["num_registered_images"] == 3


def test_reused_database_follows_the_camera_mode(short_run, tmp_path):
    _, images, _, _ = short_run
    given = tmp_path / "per_image.db"  # as a pycolmap user makes it: one camera per image
    pycolmap.logging.minloglevel = 2
    pycolmap.extract_features(given, images, camera_mode=pycolmap.CameraMode.PER_IMAGE,
                              extraction_options=pycolmap.FeatureExtractionOptions(num_threads=2))
    pycolmap.match_exhaustive(given, matching_options=pycolmap.FeatureMatchingOptions(num_threads=2))
    digest = hashlib.sha256(given.read_bytes()).hexdigest()
    res = _run("reconstruct", images, tmp_path / "out", "--database", given, "--threads", "2")
    assert res.returncode == 0, res.stderr
    assert "--camera-mode single: regrouped the 3 images of the copied database from 3 cameras into 1 camera" \
        in res.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert len(summary["cameras"]) == 1 and summary["num_registered_images"] == 3
    assert hashlib.sha256(given.read_bytes()).hexdigest() == digest
    with pycolmap.Database.open(given) as db:
        assert db.num_cameras() == 3


def test_skip_unreadable_warns_and_goes_on(tmp_path):
    images = _copy_images(SHORT, tmp_path / "images")
    (images / "broken.jpg").write_bytes(b"\xff\xd8\xff\xe0 truncated")
    res = _run("reconstruct", images, tmp_path / "out", "--threads", "2", "--skip-unreadable")
    assert res.returncode == 0, res.stderr
    assert "skipping unreadable image broken.jpg" in res.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["num_images"] == 3 and summary["skipped_images"] == ["broken.jpg"]
    assert summary["num_registered_images"] == 3


def test_version_and_python_dash_m():
    from radialinit import __version__

    res = subprocess.run([sys.executable, "-m", "radialinit", "--version"], capture_output=True, text=True)
    assert res.returncode == 0 and res.stdout.startswith(f"radialinit {__version__}"), res
    res = subprocess.run([sys.executable, "-m", "radialinit", "reconstruct", "--help"], capture_output=True, text=True)
    assert res.returncode == 0 and "--skip-unreadable" in res.stdout


def _noise_images(folder: Path, sizes):
    folder.mkdir(parents=True, exist_ok=True)
    for i, (w, h) in enumerate(sizes):
        img = cv2.GaussianBlur((np.random.default_rng(i).random((h, w)) * 255).astype(np.uint8), (0, 0), 1.5)
        cv2.imwrite(str(folder / f"noise_{i}.png"), img)


@pytest.mark.parametrize("case, message", [
    ("missing", "does not exist"),
    ("empty", "no images"),
    ("corrupt", "cannot read image .*broken.jpg .*rerun with --skip-unreadable"),
    ("mixed", "different sizes"),
    ("unmatched", "no image pair (has enough verified matches|could initialise a model)"),
    ("database", "database .* does not exist"),
    ("empty-db", "database .*given.db is an empty file, not a COLMAP database"),
    ("random-db", "given.db is not a COLMAP database \\(not an SQLite file\\)"),
    ("sqlite-db", "given.db is an SQLite file but not a COLMAP database"),
    ("output-file", "OUTPUT_DIR .*out is a file, not a folder"),
    ("output-under-file", "cannot create OUTPUT_DIR .*: .*blocker is a file, not a folder"),
])
def test_failures_give_one_line_and_nonzero_exit(case, message, tmp_path):
    images = tmp_path / "images"
    out = tmp_path / "out"
    extra = []
    if case.endswith("-db") or case.startswith("output"):
        _copy_images(SHORT[:2], images)
        given = tmp_path / "given.db"
        if case == "empty-db":
            given.write_bytes(b"")
        elif case == "random-db":
            given.write_bytes(np.random.default_rng(1).bytes(8192))
        elif case == "sqlite-db":
            con = sqlite3.connect(given)
            con.execute("CREATE TABLE photos (name TEXT)")
            con.commit()
            con.close()
        elif case == "output-file":
            out.write_text("not a folder")
        else:
            (tmp_path / "blocker").write_text("x")
            out = tmp_path / "blocker" / "out"
        if case.endswith("-db"):
            extra = ["--database", given]
    elif case == "empty":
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
    def files():
        return {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file() and p.parent != tmp_path / "out"}

    inputs = files()
    res = _run("reconstruct", images, out, "--threads", "2", "--quiet", *extra)
    line = _one_line_error(res)
    assert re.search(message, line), line
    assert "Errno" not in line and "factory" not in line
    assert files() == inputs  # inputs (and a file in the way) untouched, nothing added beside them
    if case == "output-file":
        assert out.read_text() == "not a folder"
    elif case != "unmatched":  # every argument check happens before OUTPUT_DIR is created (no INCOMPLETE left)
        assert not out.exists()
    assert not (tmp_path / "out" / "summary.json").exists()


def test_os_errors_read_as_path_and_reason():
    assert cli._one_line(PermissionError(13, "Permission denied", "/data/out/x")) == "/data/out/x: Permission denied"
    assert cli._one_line(FileNotFoundError(2, "No such file or directory", "a", None, "b")) == \
        "a -> b: No such file or directory"
    assert cli._one_line(OSError("odd")) == "odd"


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
