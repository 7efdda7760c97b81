"""radialinit.estimate_two_view: API, validation, RANSAC, kernel voting and
refinement on seeded synthetic data (seed paper protocol)."""

import numpy as np
import pytest

import radialinit
from radialinit import estimate_two_view, focal_from_F
from radialinit.division import Normalization
from radialinit.solvers import SOLVERS
from radialinit.synthetic import canonical, make_two_view, rotation_matrix, skew

SIZE = (1000, 1000)


def _need(name):
    if name not in SOLVERS:
        pytest.skip(f"solver {name} is not built yet")


def _f_distance(A, B):
    A, B = canonical(A), canonical(B)
    return min(np.linalg.norm(A - B), np.linalg.norm(A + B))


def _rotation_angle_deg(R1, R2):
    c = (np.trace(R1.T @ R2) - 1) / 2
    return np.degrees(np.arccos(np.clip(c, -1, 1)))


@pytest.fixture(scope="module")
def two_lambda_problem():
    return make_two_view(600, inlier_ratio=0.85, lambda1=-0.2, lambda2=-0.3, noise_px=0.5, seed=11)


@pytest.fixture(scope="module")
def one_lambda_problem():
    return make_two_view(600, inlier_ratio=0.85, lambda1=-0.3, noise_px=0.5, seed=12)


def _check_inliers(res, p, recall=0.85, precision=0.97):
    tp = np.sum(res.inlier_mask & p.inliers)
    assert tp / p.inliers.sum() > recall
    assert tp / res.num_inliers > precision
    assert res.num_inliers == res.inlier_mask.sum()


@pytest.mark.parametrize("solver", ["f_l1l2_9pt", "f_l1l2_12pt", "f_l1l2_16pt"])
def test_f_l1l2_ransac_recovers_model(two_lambda_problem, solver):
    _need(solver)
    p = two_lambda_problem
    res = estimate_two_view(p.x1_px, p.x2_px, SIZE, model="f_l1l2", solver=solver, seed=1)
    assert res.success and res.solver == solver and res.method == "ransac"
    assert abs(res.lambda1 + 0.2) < 0.01 and abs(res.lambda2 + 0.3) < 0.01
    assert _f_distance(res.F, p.F) < 0.02
    assert res.E is None and res.R is None
    _check_inliers(res, p)
    assert res.num_iterations >= 100 and res.runtime_s > 0
    assert res.normalization1 == p.normalization


def test_default_solver_follows_the_table(two_lambda_problem, one_lambda_problem):
    """The defaults are the fastest solvers at equal accuracy (scripts/bench_estimators.py):
    the 12-point GEP for f_l1l2, Fitzgibbon's 9-point QEP for f_l."""
    p = two_lambda_problem
    res = estimate_two_view(p.x1_px, p.x2_px, SIZE, max_iterations=200)
    assert res.solver == "f_l1l2_12pt" and res.model == "f_l1l2"
    assert abs(res.lambda1 + 0.2) < 0.01 and abs(res.lambda2 + 0.3) < 0.01
    p = one_lambda_problem
    res = estimate_two_view(p.x1_px, p.x2_px, SIZE, model="f_l")
    assert res.solver == "f_l_9pt" and abs(res.lambda1 + 0.3) < 0.01
    assert estimate_two_view(p.x1_px, p.x2_px, SIZE, model="e_l", focal1=p.focal, max_iterations=100).solver == "e_l_6pt"


@pytest.mark.parametrize("solver", ["f_l_8pt", "f_l_9pt"])
def test_f_l_ransac_with_focal_gives_pose(one_lambda_problem, solver):
    _need(solver)
    p = one_lambda_problem
    res = estimate_two_view(p.x1_px, p.x2_px, SIZE, model="f_l", solver=solver, focal1=p.focal, seed=2)
    assert res.success and res.lambda1 == res.lambda2
    assert abs(res.lambda1 + 0.3) < 0.01
    _check_inliers(res, p)
    assert _rotation_angle_deg(res.R, p.R) < 1.0
    assert np.degrees(np.arccos(np.clip(res.t @ p.t / np.linalg.norm(p.t), -1, 1))) < 3.0
    assert _f_distance(res.E, p.E) < 0.03
    assert res.colmap_k(p.focal) == pytest.approx(res.lambda1 * (p.focal / 500.0) ** 2)
    assert res.lambda_px(2) == pytest.approx(res.lambda2 / 500.0**2)


def test_e_l_ransac_gives_pose():
    _need("e_l_6pt")
    p = make_two_view(600, inlier_ratio=0.85, lambda1=-0.3, noise_px=0.5, focal=400.0, seed=13)
    res = estimate_two_view(p.x1_px, p.x2_px, SIZE, model="e_l", focal1=400.0, seed=3)
    assert res.success and res.solver == "e_l_6pt"
    assert abs(res.lambda1 + 0.3) < 0.015
    _check_inliers(res, p)
    assert _rotation_angle_deg(res.R, p.R) < 1.0
    assert _f_distance(res.E, p.E) < 0.03


def test_same_seed_same_result(two_lambda_problem):
    p = two_lambda_problem
    a = estimate_two_view(p.x1_px, p.x2_px, SIZE, solver="f_l1l2_16pt", seed=5, max_iterations=300)
    b = estimate_two_view(p.x1_px, p.x2_px, SIZE, solver="f_l1l2_16pt", seed=5, max_iterations=300)
    assert a.lambda1 == b.lambda1 and a.lambda2 == b.lambda2 and a.num_iterations == b.num_iterations
    np.testing.assert_array_equal(a.F, b.F)
    np.testing.assert_array_equal(a.inlier_mask, b.inlier_mask)


def test_refinement_improves_lambda_accuracy():
    """Median |Δλ| over seeded instances: the final robust LM beats the best
    RANSAC hypothesis (both with LO off, so only the final step differs)."""
    err_raw, err_ref = [], []
    for seed in range(6):
        p = make_two_view(500, inlier_ratio=0.9, lambda1=-0.2, lambda2=-0.3, noise_px=1.0, seed=100 + seed)
        kw = dict(solver="f_l1l2_16pt", seed=seed, local_optimization=False, max_iterations=300)
        raw = estimate_two_view(p.x1_px, p.x2_px, SIZE, refine=False, **kw)
        ref = estimate_two_view(p.x1_px, p.x2_px, SIZE, refine=True, **kw)
        err_raw += [abs(raw.lambda1 + 0.2), abs(raw.lambda2 + 0.3)]
        err_ref += [abs(ref.lambda1 + 0.2), abs(ref.lambda2 + 0.3)]
        assert ref.num_inliers >= raw.num_inliers
    assert np.median(err_ref) < 0.01
    assert np.median(err_ref) < 0.5 * np.median(err_raw)


@pytest.mark.parametrize("solver", ["f_l1l2_12pt", "f_l1l2_16pt"])
def test_kernel_voting_two_lambdas_noise_free(solver):
    """Noise-free matches with 15% mismatches: the clean samples' roots coincide, so
    the highest peak of the 2-D density is the true (λ1, λ2), up to the pull of
    contaminated roots within a bandwidth on the mean shift (measured 0.0033 for
    16pt, whose 100 samples hold only ~7 clean ones)."""
    p = make_two_view(600, inlier_ratio=0.85, lambda1=-0.2, lambda2=-0.3, noise_px=0.0, seed=21)
    res = estimate_two_view(p.x1_px, p.x2_px, SIZE, solver=solver, method="kernel_voting", seed=4)
    assert res.success and res.method == "kernel_voting"
    n = len(res.vote_grid)
    assert res.vote_density.shape == (n, n)
    assert res.vote_grid[0] == pytest.approx(-1.0) and res.vote_grid[-1] == pytest.approx(1.0)
    i, j = np.unravel_index(np.argmax(res.vote_density), res.vote_density.shape)
    assert abs(res.vote_grid[i] - res.vote_lambda1) < 0.01 and abs(res.vote_grid[j] - res.vote_lambda2) < 0.01
    assert abs(res.vote_lambda1 + 0.2) < 0.006 and abs(res.vote_lambda2 + 0.3) < 0.006
    assert np.all(np.abs(res.vote_roots) < 1.0) and res.vote_roots.shape[1] == 2
    assert 1 <= len(res.vote_peaks) <= 3
    np.testing.assert_array_equal(res.vote_peaks[0], [res.vote_lambda1, res.vote_lambda2])
    gaps = [np.linalg.norm(a - b) for k, a in enumerate(res.vote_peaks) for b in res.vote_peaks[:k]]
    assert all(g > 0.02 for g in gaps)  # distinct modes, a bandwidth apart at least
    assert abs(res.lambda1 + 0.2) < 1e-6 and abs(res.lambda2 + 0.3) < 1e-6
    np.testing.assert_array_equal(res.inlier_mask, p.inliers)


def test_kernel_voting_single_lambda_noise_free():
    p = make_two_view(600, inlier_ratio=0.85, lambda1=-0.3, noise_px=0.0, seed=22)
    res = estimate_two_view(p.x1_px, p.x2_px, SIZE, model="f_l", solver="f_l_9pt", method="kernel_voting", seed=4)
    assert res.success
    assert res.vote_density.ndim == 1 and res.vote_density.shape == res.vote_grid.shape
    assert abs(res.vote_grid[np.argmax(res.vote_density)] - res.vote_lambda1) < 0.01
    assert abs(res.vote_lambda1 + 0.3) < 0.002 and res.vote_lambda1 == res.vote_lambda2
    assert abs(res.lambda1 + 0.3) < 1e-6


def test_kernel_voting_then_refinement_on_noisy_data(two_lambda_problem):
    """σ = 0.5 px, 15% mismatches: with K = 100 only ~14 of the 12-tuples are clean
    and their roots scatter by ~0.03, so the peak may miss (here it does); the
    fixed-λ RANSAC and the final refinement with free λ still reach < 0.01."""
    p = two_lambda_problem
    res = estimate_two_view(p.x1_px, p.x2_px, SIZE, solver="f_l1l2_12pt", method="kernel_voting", seed=4)
    assert res.success
    assert abs(res.lambda1 + 0.2) < 0.01 and abs(res.lambda2 + 0.3) < 0.01
    _check_inliers(res, p)


def test_nothing_found_is_not_an_error():
    rng = np.random.default_rng(0)
    x1, x2 = rng.random((40, 2)) * 1000, rng.random((40, 2)) * 1000
    res = estimate_two_view(x1, x2, SIZE, solver="f_l1l2_16pt", max_iterations=200)
    assert not res.success and res.F is None and res.num_inliers == 0
    assert res.inlier_mask.shape == (40,) and not res.inlier_mask.any()
    same = np.full((30, 2), 500.0)
    assert not estimate_two_view(same, same, SIZE, solver="f_l1l2_16pt", max_iterations=50).success


def test_principal_point_and_second_image_size(two_lambda_problem):
    p = two_lambda_problem
    shift = np.array([30.0, -20.0])
    res = estimate_two_view(p.x1_px + shift, p.x2_px, SIZE, (1000, 1000), solver="f_l1l2_16pt",
                            principal_point1=(530.0, 480.0), seed=1)
    assert res.normalization1.center == (530.0, 480.0)
    assert abs(res.lambda1 + 0.2) < 0.01 and abs(res.lambda2 + 0.3) < 0.01


def test_distances_method_matches_inlier_mask(two_lambda_problem):
    p = two_lambda_problem
    res = estimate_two_view(p.x1_px, p.x2_px, SIZE, solver="f_l1l2_16pt", seed=1)
    np.testing.assert_array_equal(res.distances(p.x1_px, p.x2_px) < res.threshold_px, res.inlier_mask)


def test_focal_from_F_generic_pose():
    """Shared focal from F with known principal point, on a generic pose built by
    hand (optical axes that do not meet; fixating cameras are the degenerate case)."""
    f, norm = 700.0, Normalization.from_image_size(1000, 800)
    R = rotation_matrix([0.3, 1.0, 0.2], 0.35)
    t = np.array([1.0, 0.2, 0.3])
    kinv = np.diag([norm.scale / f, norm.scale / f, 1.0])
    F = kinv @ skew(t) @ R @ kinv
    assert focal_from_F(F, norm) == pytest.approx(f, rel=1e-6)
    with pytest.raises(ValueError, match="F must be"):
        focal_from_F(np.eye(2), norm)


def test_result_type_is_exported():
    assert radialinit.TwoViewResult is type(
        estimate_two_view(*(make_two_view(60, seed=2).x1_px,) * 2, SIZE, solver="f_l1l2_16pt", max_iterations=20))


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(x1_px=np.zeros((20, 3))), "x1_px"),
        (dict(x2_px=np.zeros((19, 2))), "same number"),
        (dict(x1_px=np.full((20, 2), np.nan)), "non-finite"),
        (dict(x1_px=np.zeros((10, 2)), x2_px=np.zeros((10, 2))), "at least 16"),
        (dict(image_size1=(0, 100)), "width"),
        (dict(image_size1=(100, np.inf)), "height"),
        (dict(image_size1=100), "image_size1"),
        (dict(image_size2=(100, -1)), "height"),
        (dict(model="f_k"), "model"),
        (dict(solver="f_nope"), "solver"),
        (dict(solver="f_l_9pt"), "does not solve"),
        (dict(method="lmeds"), "method"),
        (dict(threshold_px=0.0), "threshold_px"),
        (dict(threshold_px=np.nan), "threshold_px"),
        (dict(focal1=-3.0), "focal1"),
        (dict(focal1=100.0, focal2=0.0), "focal2"),
        (dict(max_iterations=0), "max_iterations"),
        (dict(max_iterations=2.5), "max_iterations"),
        (dict(seed=-1), "seed"),
        (dict(lambda_range=(1, -1)), "lambda_range"),
        (dict(principal_point1=(np.nan, 0)), "principal_point"),
        (dict(voting_bandwidth=0), "voting_bandwidth"),
        (dict(voting_peaks=0), "voting_peaks"),
        (dict(voting_grid_step=1e-6), "voting_grid_step"),
        (dict(scoring="lmeds"), "scoring"),
        (dict(success_probability=1.0), "success_probability"),
    ],
)
def test_validation(kwargs, match):
    rng = np.random.default_rng(0)
    args = dict(x1_px=rng.random((20, 2)) * 100, x2_px=rng.random((20, 2)) * 100, image_size1=(100, 100),
                solver="f_l1l2_16pt")
    args.update(kwargs)
    x1, x2, size = args.pop("x1_px"), args.pop("x2_px"), args.pop("image_size1")
    with pytest.raises(ValueError, match=match):
        estimate_two_view(x1, x2, size, **args)


def test_e_l_requires_focal():
    _need("e_l_6pt")
    with pytest.raises(ValueError, match="focal1"):
        estimate_two_view(np.zeros((20, 2)), np.zeros((20, 2)), SIZE, model="e_l")
