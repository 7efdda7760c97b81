import numpy as np
import pytest

from radialinit import division, synthetic


def epipolar_residuals(p, which="F"):
    if which == "F":
        u1, u2, M = division.lift(p.x1_n, p.lambda1_n), division.lift(p.x2_n, p.lambda2_n), p.F
    else:
        u1, u2, M = division.lift(p.x1_c, p.lambda1_c), division.lift(p.x2_c, p.lambda2_c), p.E
    u1 /= np.linalg.norm(u1, axis=1, keepdims=True)
    u2 /= np.linalg.norm(u2, axis=1, keepdims=True)
    return np.einsum("ij,jk,ik->i", u2, M, u1)


@pytest.mark.parametrize("lams", [(-0.2, -0.3), (-0.01, -0.7), (0.0, 0.0), (0.1, -0.5)])
def test_true_matches_satisfy_the_epipolar_constraint(lams):
    p = synthetic.make_two_view(1000, inlier_ratio=0.8, lambda1=lams[0], lambda2=lams[1], seed=3)
    assert p.inliers.sum() == 800 and len(p.x1_px) == 1000
    for which in "FE":
        r = np.abs(epipolar_residuals(p, which))
        assert r[p.inliers].max() < 1e-12
        assert np.median(r[~p.inliers]) > 1e-3  # mismatches do not


def test_points_lie_in_the_image_and_fill_it():
    p = synthetic.make_two_view(1000, lambda1=-0.3, seed=0)
    w, h = p.image_size
    for x in (p.x1_px, p.x2_px):
        assert (x >= 0).all() and (x[:, 0] <= w).all() and (x[:, 1] <= h).all()
        assert np.percentile(np.linalg.norm(p.normalization.normalize(x), axis=1), 95) > 0.8


def test_points_are_in_front_of_both_cameras():
    p = synthetic.make_two_view(500, seed=1)
    X = p.points3D
    assert (X[:, 2] > 0).all() and ((X @ p.R.T + p.t)[:, 2] > 0).all()


def test_noise_has_the_requested_sigma_in_pixels():
    a = synthetic.make_two_view(2000, noise_px=0.0, seed=5)
    b = synthetic.make_two_view(2000, noise_px=1.5, seed=5)
    assert not np.array_equal(a.x1_px, b.x1_px)
    # same seed, same geometry: noise is drawn last, so b - a is the noise
    assert np.std(b.x1_px - a.x1_px) == pytest.approx(1.5, rel=0.1)


def test_seeded_and_reproducible():
    a = synthetic.make_two_view(100, inlier_ratio=0.9, noise_px=1.0, seed=42)
    b = synthetic.make_two_view(100, inlier_ratio=0.9, noise_px=1.0, seed=42)
    c = synthetic.make_two_view(100, inlier_ratio=0.9, noise_px=1.0, seed=43)
    np.testing.assert_array_equal(a.x1_px, b.x1_px)
    assert not np.array_equal(a.x1_px, c.x1_px)


def test_ground_truth_is_consistent():
    p = synthetic.make_two_view(10, lambda1=-0.2, lambda2=-0.3, focal=700.0, seed=2)
    np.testing.assert_allclose(p.R @ p.R.T, np.eye(3), atol=1e-12)
    assert abs(np.linalg.det(p.F)) < 1e-12 and abs(np.linalg.det(p.E)) < 1e-12
    assert p.lambda1_c == pytest.approx(-0.2 * (700.0 / 500.0) ** 2)
    s = np.linalg.svd(p.E, compute_uv=False)
    assert s[0] == pytest.approx(s[1])


def test_minimal_instances_shapes_and_ranges():
    x1s, x2s, gts = synthetic.minimal_instances(9, 50, lambda1=(-0.8, 0.1), lambda2=(-0.8, 0.1), seed=0)
    assert x1s.shape == x2s.shape == (50, 9, 2)
    l1 = np.array([g.lambda1_n for g in gts])
    l2 = np.array([g.lambda2_n for g in gts])
    assert (l1 >= -0.8).all() and (l1 <= 0.1).all() and not np.allclose(l1, l2)
    x1c, _, gtc = synthetic.minimal_instances(6, 5, lambda1=-0.3, calibrated=True, seed=0)
    assert x1c.shape == (5, 6, 2)
    np.testing.assert_allclose(x1c[0], gtc[0].x1_c)


@pytest.mark.parametrize("kw, match", [
    (dict(num_points=0), "num_points"),
    (dict(inlier_ratio=1.5), "inlier_ratio"),
    (dict(noise_px=-1.0), "noise_px"),
    (dict(num_points=2.5), "num_points"),
    (dict(seed=-1), "seed must be"),
    (dict(image_size=(10, 10, 3)), "image_size must be"),
])
def test_bad_arguments(kw, match):
    with pytest.raises(ValueError, match=match):
        synthetic.make_two_view(**kw)
