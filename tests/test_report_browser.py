"""report.html as a person sees it: rendered by a real headless Chromium,
the screenshot checked, every embedded image decoded and no placeholder
(None, nan, –) where a number should be.

Needs Debian's chromium (``apt-get install -y chromium``): the test fails,
not skips, without it."""

import base64
import html
import os
import re
import shutil
import subprocess
from html.parser import HTMLParser

import cv2
import numpy as np
import pytest

from radialinit import report
from test_report import _two_methods

WIDTH, HEIGHT = 1400, 3000
PLACEHOLDER = re.compile(r"\bNone\b|\bnan\b|\bNaN\b|–|\binf\b")


def _chromium() -> str:
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        pytest.fail("chromium is not installed: the report's browser test needs it "
                    "(Debian: apt-get update && apt-get install -y chromium)")
    return path


class _Page(HTMLParser):
    """The page's table cells (text) and image sources."""

    def __init__(self):
        super().__init__()
        self.cells, self.images, self._cell = [], [], None

    def handle_starttag(self, tag, attrs):
        if tag in ("td", "th"):
            self._cell = []
        elif tag == "img":
            self.images.append(dict(attrs).get("src", ""))

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.cells.append("".join(self._cell))
            self._cell = None


def _screenshot(page, tmp_path):
    shot = tmp_path / "screenshot.png"
    res = subprocess.run(
        [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
         f"--user-data-dir={tmp_path / 'chromium-profile'}", f"--screenshot={shot}",
         f"--window-size={WIDTH},{HEIGHT}", f"file://{page}"],
        capture_output=True, text=True, timeout=120)
    assert res.returncode == 0 and shot.is_file(), res.stderr[-2000:]
    keep = os.environ.get("RADIALINIT_REPORT_SCREENSHOT")  # to look at it: a path to copy it to
    if keep:
        shutil.copyfile(shot, keep)
    return shot


def _check_page(page, tmp_path, num_images):
    text = page.read_text()
    parsed = _Page()
    parsed.feed(text)
    assert len(parsed.images) == num_images
    for src in parsed.images:
        assert src.startswith("data:image/png;base64,"), src[:60]
        img = cv2.imdecode(np.frombuffer(base64.b64decode(src.split(",", 1)[1]), np.uint8), cv2.IMREAD_COLOR)
        assert img is not None and img.shape[0] > 50 and img.shape[1] > 50  # decodes, not an empty plot
        assert img.std() > 5
    assert parsed.cells
    bad = [c for c in parsed.cells if PLACEHOLDER.search(html.unescape(c))]
    assert not bad, bad
    assert "Reconstruction(" not in text

    shot = cv2.imread(str(_screenshot(page, tmp_path)), cv2.IMREAD_COLOR)
    assert shot is not None, "the screenshot is not a valid PNG"
    assert shot.shape[:2] == (HEIGHT, WIDTH)
    # Not blank: a table and plots mean many non-white pixels, and more than one colour.
    assert (shot < 200).any(axis=2).mean() > 0.01
    assert len(np.unique(shot.reshape(-1, 3)[::97], axis=0)) > 20
    # The highlighted best cells are drawn (their green background).
    assert (np.abs(shot.astype(int) - [0xd9, 0xf2, 0xd9][::-1]).sum(axis=2) < 6).sum() > 500


def test_report_with_ground_truth_renders_in_chromium(tmp_path):
    gt, image_dir, methods = _two_methods(tmp_path)
    gt_dir = tmp_path / "gt"
    gt_dir.mkdir()
    gt.write_text(str(gt_dir))
    report.write_report(tmp_path, image_dir, methods, gt, ground_truth_path=gt_dir)
    _check_page(tmp_path / "report.html", tmp_path, 4)  # λ votes, preview, centres, radial profiles


def test_report_without_ground_truth_and_a_failed_method_renders_in_chromium(tmp_path):
    _, image_dir, methods = _two_methods(tmp_path)
    methods["colmap-division"] = ([], {"num_images": 5, "num_registered_images": 0, "num_points3D": 0,
                                       "mean_reprojection_error_px": None, "mean_track_length": None,
                                       "runtime_s": 2.0, "cameras": [],
                                       "init": {"method": "colmap-division", "fallback": None}}, None)
    report.write_report(tmp_path, image_dir, methods)
    _check_page(tmp_path / "report.html", tmp_path, 2)


def test_a_placeholder_or_a_broken_image_is_caught(tmp_path):
    page = tmp_path / "report.html"
    page.write_text("<table><tr><td>nan</td></tr></table>")
    with pytest.raises(AssertionError):
        _check_page(page, tmp_path, 0)
    page.write_text("<table><tr><td>1.0</td></tr></table><img src='data:image/png;base64,aGVsbG8='>")
    with pytest.raises(AssertionError):
        _check_page(page, tmp_path, 1)
