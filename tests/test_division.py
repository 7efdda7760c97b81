import numpy as np
import pycolmap
import pytest

from radialinit import division
from radialinit.division import Normalization


def random_points(rng, n=2000, radius=1.5):
    return rng.uniform(-radius, radius, size=(n, 2))


@pytest.mark.parametrize("lam", [-0.9, -0.3, -0.01, 0.0, 0.05, 0.3])
def test_undistort_inverts_distort(lam):
    rng = np.random.default_rng(0)
    xu = random_points(rng)
    xd = division.distort(xu, lam)
    ok = np.isfinite(xd).all(axis=1)
    if lam <= 0:
        assert ok.all(), "barrel distortion reaches every undistorted point"
    np.testing.assert_allclose(division.undistort(xd[ok], lam), xu[ok], rtol=1e-12, atol=1e-12)


def test_distort_marks_unreachable_points_nan():
    lam = 0.3  # r_u max = 1 / (2 sqrt(0.3)) ≈ 0.913
    xu = np.array([[0.5, 0.0], [0.9, 0.0], [0.92, 0.0], [3.0, 4.0]])
    xd = division.distort(xu, lam)
    assert np.isfinite(xd[:2]).all()
    assert np.isnan(xd[2:]).all()


def test_undistort_is_exact_division_model():
    xd = np.array([[0.3, -0.4], [1.0, 0.0]])
    lam = -0.2
    r2 = (xd**2).sum(1, keepdims=True)
    np.testing.assert_array_equal(division.undistort(xd, lam), xd / (1 + lam * r2))
    np.testing.assert_array_equal(division.lift(xd, lam)[:, 2], 1 + lam * r2[:, 0])


def test_undistort_beyond_ninety_degrees_is_nan():
    lam = -0.5  # 1 + λ r² = 0 at r = sqrt(2)
    out = division.undistort([[1.0, 0.0], [1.5, 0.0]], lam)
    assert np.isfinite(out[0]).all() and np.isnan(out[1]).all()


def test_normalization_round_trip_and_convention():
    n = Normalization.from_image_size(640, 480)
    assert n.center == (320.0, 240.0) and n.scale == 320.0
    px = np.array([[0.0, 0.0], [640.0, 480.0], [100.5, 7.25]])
    np.testing.assert_allclose(n.denormalize(n.normalize(px)), px)
    np.testing.assert_allclose(n.normalize([[640.0, 240.0]]), [[1.0, 0.0]])


def test_lambda_unit_conversions_round_trip():
    s, f, lam_n = 320.0, 250.0, -0.37
    assert division.lambda_px_to_n(division.lambda_n_to_px(lam_n, s), s) == pytest.approx(lam_n)
    assert division.k_to_lambda_n(division.lambda_n_to_k(lam_n, f, s), f, s) == pytest.approx(lam_n)
    assert division.lambda_n_to_k(lam_n, f, s) == pytest.approx(lam_n * (f / s) ** 2)


@pytest.mark.parametrize("model", ["SIMPLE_DIVISION", "DIVISION"])
def test_camera_matches_colmap_unprojection(model):
    """Our undistortion in normalized units must equal COLMAP's cam_from_img."""
    w, h, f, lam_n = 640, 480, 230.0, -0.42
    cam = division.camera_from_lambda(lam_n, f, w, h, principal_point=(322.0, 237.5), model=model)
    rng = np.random.default_rng(1)
    px = rng.uniform([0, 0], [w, h], size=(500, 2))
    norm = Normalization.from_image_size(w, h, (322.0, 237.5))
    ours = division.undistort(norm.normalize(px), lam_n) * norm.scale / f  # calibrated, undistorted
    ok = np.isfinite(ours).all(axis=1)
    theirs = np.asarray(cam.cam_from_img(px[ok]))
    np.testing.assert_allclose(theirs, ours[ok], rtol=1e-9, atol=1e-12)
    lam_back, norm_back = division.lambda_from_camera(cam)
    assert lam_back == pytest.approx(lam_n) and norm_back == norm


def test_lambda_from_camera_refuses_other_models():
    cam = pycolmap.Camera(model="SIMPLE_RADIAL", width=100, height=100, params=[100, 50, 50, 0.1])
    with pytest.raises(ValueError, match="SIMPLE_DIVISION"):
        division.lambda_from_camera(cam)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: division.undistort(np.zeros((3, 3)), -0.1), r"x_d must be an \(N, 2\)"),
        (lambda: division.distort([[np.nan, 0.0]], -0.1), "x_u contains a non-finite"),
        (lambda: division.lambda_n_to_k(-0.1, 0.0, 1.0), "focal must be positive"),
        (lambda: Normalization.from_image_size(-5, 10), "width must be positive"),
        (lambda: division.camera_from_lambda(-0.1, 100, 64, 48, model="PINHOLE"), "model must be"),
        (lambda: division.camera_from_lambda(float("nan"), 100, 64, 48), "lambda_n must be finite"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_accepts_lists_and_non_contiguous_arrays():
    a = np.arange(20.0).reshape(5, 4)[:, ::2] / 20
    np.testing.assert_allclose(division.undistort(a, -0.1), division.undistort(a.tolist(), -0.1))
