"""The image circle of a fisheye lens, and the principal point it gives."""

import json
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from radialinit.image_circle import detect_image_circle, fit_circle

EXAMPLE = Path(__file__).resolve().parents[1] / "example_data"
REALDATA = Path(__file__).resolve().parents[2] / "shared" / "realdata"


def _disc_images(folder, center, radius, size=(640, 480), n=4, seed=0):
    """Textured images, dark (noisy) outside a soft-edged disc."""
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    w, h = size
    yy, xx = np.mgrid[0:h, 0:w]
    r = np.hypot(xx + 0.5 - center[0], yy + 0.5 - center[1])
    lit = np.clip(radius - r + 0.5, 0, 1)  # one-pixel antialiased rim
    paths = []
    for i in range(n):
        tex = cv2.resize(rng.uniform(40, 230, (h // 8, w // 8)), (w, h), interpolation=cv2.INTER_CUBIC)
        img = np.clip(tex * lit * (1 - 0.4 * (r / radius) ** 2) + rng.normal(0, 2, (h, w)) + 3, 0, 255)
        paths.append(folder / f"im{i}.png")
        cv2.imwrite(str(paths[-1]), img.astype(np.uint8))
    return paths


@pytest.mark.parametrize("center, radius", [((326.3, 233.8), 220.0), ((313.0, 250.5), 300.0)])
def test_detects_the_circle(tmp_path, center, radius):
    # The second circle is cut at the top and bottom of the sensor, as in real 180° captures.
    circle = detect_image_circle(_disc_images(tmp_path, center, radius))
    assert circle is not None
    assert np.hypot(circle.center[0] - center[0], circle.center[1] - center[1]) < 0.6
    assert circle.radius == pytest.approx(radius, abs=1.5)
    assert circle.arc_deg >= 180.0


def test_no_circle_where_the_field_covers_the_sensor():
    images = sorted((EXAMPLE / "room_division" / "images").iterdir())
    assert detect_image_circle(images) is None


def test_unreadable_or_missing_images_give_nothing(tmp_path):
    (tmp_path / "bad.jpg").write_bytes(b"not an image")
    assert detect_image_circle([tmp_path / "bad.jpg", tmp_path / "missing.png"]) is None


@pytest.mark.skipif(not REALDATA.is_dir(), reason="../shared/realdata is not beside this checkout")
def test_real_200_degree_lens_principal_point():
    base = REALDATA / "boofcv_theta_fisheye"
    cal = json.loads((base / "calibration.json").read_text())["cameras"]["chessboard"]["params"]
    true = (cal["cx"] + 0.5, cal["cy"] + 0.5)  # the source's integer pixel centres -> COLMAP's
    circle = detect_image_circle(sorted((base / "images" / "chessboard").glob("*.jpg")))
    assert circle is not None
    assert np.hypot(circle.center[0] - true[0], circle.center[1] - true[1]) < 2.5  # image centre: 40 px off


def test_fit_circle_is_exact_and_checks_its_input():
    a = np.linspace(0, 2, 7)
    c, r = fit_circle(np.column_stack([3 + 5 * np.cos(a), -2 + 5 * np.sin(a)]))
    np.testing.assert_allclose(c, [3, -2], atol=1e-12)
    assert r == pytest.approx(5.0)
    with pytest.raises(ValueError, match="finite"):
        fit_circle([[0, 0], [1, np.nan], [2, 2]])
    with pytest.raises(ValueError, match="N >= 3"):
        fit_circle([[0, 0], [1, 1]])
