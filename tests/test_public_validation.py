"""Validation of the public surface (issue 7, item 1): every solver of the
table, solvers.batch, division.*, synthetic.*, estimate_two_view and its result.

Input that can be read as (N, 2) numbers (lists, int and float32 arrays,
Fortran-ordered and strided views) is accepted and gives the same answer as
the float64 array; anything else raises ValueError whose message names the
argument and the problem. Degenerate but well-formed input (duplicate or
identical points, points outside the image) is accepted and answered.
"""

from __future__ import annotations

import numpy as np
import pytest

from adversarial import IMAGE_SIZE, SCALE, scene
from radialinit import division, estimate_two_view, focal_from_F, solvers, synthetic
from radialinit.division import Normalization
from radialinit.two_view import MODELS, essential_from_F

NAMES = list(solvers.SOLVERS)


def float_variants(x: np.ndarray):
    """Readings of the same integer-valued coordinates in every accepted form."""
    wide = np.zeros((len(x), 4))
    wide[:, ::2] = x
    return {
        "list": x.tolist(),
        "int64": x.astype(np.int64),
        "int32": x.astype(np.int32),
        "float32": x.astype(np.float32),
        "fortran": np.asfortranarray(x),
        "strided": wide[:, ::2],
        "reversed_view": x[::-1][::-1],
    }


def integer_points(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A scene rounded to integers (exact in every numeric type above)."""
    x1, x2 = scene(n, np.random.default_rng(seed))
    return np.round(x1 * 100), np.round(x2 * 100)


def solve(name, x1, x2):
    return [(s.M.tobytes(), s.lambda1, s.lambda2) for s in getattr(solvers, name)(x1, x2)]


# ------------------------------------------------------------------ solvers


@pytest.mark.parametrize("name", NAMES)
def test_solver_accepts_every_numeric_form(name):
    x1, x2 = integer_points(solvers.SOLVERS[name].num_points, seed=1)
    expected = solve(name, x1, x2)
    for form, (a, b) in {k: (v, float_variants(x2)[k]) for k, v in float_variants(x1).items()}.items():
        assert solve(name, a, b) == expected, form


@pytest.mark.parametrize("name", NAMES)
def test_solver_refuses_bad_point_sets(name):
    spec = solvers.SOLVERS[name]
    n = spec.num_points
    x1, x2 = scene(n + 2, np.random.default_rng(0))
    nan2 = x2[:n].copy()
    nan2[n - 1, 0] = np.nan
    inf1 = x1[:n].copy()
    inf1[0, 1] = -np.inf
    cases = [
        ((x1[: n - 1], x2[: n - 1]), rf"x1 must have (at least|exactly) {n} points, got {n - 1}"),
        ((x1[:0], x2[:0]), rf"x1 must have (at least|exactly) {n} points, got 0"),
        ((x1[:n], x2[: n + 1]), "x1 and x2 must have the same number of points"),
        ((x1[:n], nan2), rf"x2 contains a non-finite value .* row {n - 1}"),
        ((inf1, x2[:n]), r"x1 contains a non-finite value .* row 0"),
    ]
    if not spec.least_squares:
        cases.append(((x1, x2), rf"x1 must have exactly {n} points, got {n + 2}"))
    for (a, b), message in cases:
        with pytest.raises(ValueError, match=message):
            getattr(solvers, name)(a, b)


@pytest.mark.parametrize("name", NAMES)
def test_solver_answers_duplicate_and_identical_points(name):
    n = solvers.SOLVERS[name].num_points
    x1, x2 = scene(n, np.random.default_rng(2))
    x1[1], x2[1] = x1[0], x2[0]
    point = np.array([[0.25, -0.5]])
    for a, b in [(x1, x2), (np.repeat(point, n, 0), np.repeat(point, n, 0))]:
        for s in getattr(solvers, name)(a, b):
            assert np.all(np.isfinite(s.M)) and np.isfinite(s.lambda1) and np.isfinite(s.lambda2)


@pytest.mark.parametrize("name", NAMES)
def test_batch_accepts_every_numeric_form_and_refuses_bad_input(name):
    n = solvers.SOLVERS[name].num_points
    pairs = [integer_points(n, seed) for seed in range(3)]
    x1s, x2s = np.stack([p[0] for p in pairs]), np.stack([p[1] for p in pairs])
    expected = solvers.batch(name, x1s, x2s)
    for form in (lambda a: a.tolist(), lambda a: a.astype(np.int32), np.asfortranarray, lambda a: a[:, ::-1][:, ::-1]):
        got = solvers.batch(name, form(x1s), form(x2s))
        for e, g in zip(expected, got):
            np.testing.assert_array_equal(e, g)
    bad = x1s.copy()
    bad[2, 0, 1] = np.inf
    for (a, b), message in [
        ((x1s[0], x2s[0]), r"x1s must be a \(B, N, 2\) array"),
        ((x1s, x2s[..., :1]), r"x2s must be a \(B, N, 2\) array"),
        ((x1s, x2s[:2]), "x1s and x2s must have the same shape"),
        ((bad, x2s), "must be finite"),
    ]:
        with pytest.raises(ValueError, match=message):
            solvers.batch(name, a, b)


@pytest.mark.parametrize("name", ["nope", None, 3, ""])
def test_batch_refuses_unknown_names(name):
    with pytest.raises(ValueError, match="unknown solver"):
        solvers.batch(name, np.zeros((1, 9, 2)), np.zeros((1, 9, 2)))


# ------------------------------------------------------------------ division

POINT_FUNCTIONS = {
    "lift": (lambda x: division.lift(x, -0.2), "x_d"),
    "undistort": (lambda x: division.undistort(x, -0.2), "x_d"),
    "distort": (lambda x: division.distort(x, -0.2), "x_u"),
    "normalize": (Normalization.from_image_size(640, 480).normalize, "x_px"),
    "denormalize": (Normalization.from_image_size(640, 480).denormalize, "x_n"),
}


@pytest.mark.parametrize("fn_name", POINT_FUNCTIONS)
def test_division_point_functions_accept_numeric_forms(fn_name):
    fn, _ = POINT_FUNCTIONS[fn_name]
    x = np.round(np.random.default_rng(3).uniform(-5, 5, (7, 2)))
    expected = fn(x)
    for form, v in float_variants(x).items():
        np.testing.assert_array_equal(fn(v), expected, err_msg=form)
    assert fn(np.zeros((0, 2))).shape[0] == 0


@pytest.mark.parametrize("fn_name", POINT_FUNCTIONS)
@pytest.mark.parametrize(
    "bad, problem",
    [
        (np.zeros((4, 3)), r"must be an \(N, 2\) array"),
        (np.zeros(2), r"must be an \(N, 2\) array"),
        (np.zeros((2, 2, 2)), r"must be an \(N, 2\) array"),
        (None, r"must be an \(N, 2\) array"),
        ([["a", "b"]], r"must be an \(N, 2\) array of numbers"),
        ([[1.0, 2.0], [3.0]], r"must be an \(N, 2\) array of numbers"),
        ([[0.0, 0.0], [np.nan, 1.0]], "contains a non-finite value .* row 1"),
        ([[np.inf, 0.0]], "contains a non-finite value .* row 0"),
    ],
)
def test_division_point_functions_refuse_bad_points(fn_name, bad, problem):
    fn, arg = POINT_FUNCTIONS[fn_name]
    with pytest.raises(ValueError, match=f"{arg} {problem}"):
        fn(bad)


CONVERSIONS = {
    "lambda_n_to_px": (lambda v: division.lambda_n_to_px(-0.2, v), "scale"),
    "lambda_px_to_n": (lambda v: division.lambda_px_to_n(-1e-6, v), "scale"),
    "lambda_n_to_k/focal": (lambda v: division.lambda_n_to_k(-0.2, v, 320.0), "focal"),
    "lambda_n_to_k/scale": (lambda v: division.lambda_n_to_k(-0.2, 300.0, v), "scale"),
    "k_to_lambda_n/focal": (lambda v: division.k_to_lambda_n(-0.2, v, 320.0), "focal"),
    "k_to_lambda_n/scale": (lambda v: division.k_to_lambda_n(-0.2, 300.0, v), "scale"),
    "from_image_size/width": (lambda v: Normalization.from_image_size(v, 480), "width"),
    "from_image_size/height": (lambda v: Normalization.from_image_size(640, v), "height"),
    "camera_from_lambda/focal": (lambda v: division.camera_from_lambda(-0.2, v, 640, 480), "focal"),
    "camera_from_lambda/width": (lambda v: division.camera_from_lambda(-0.2, 300.0, v, 480), "width"),
    "camera_from_lambda/height": (lambda v: division.camera_from_lambda(-0.2, 300.0, 640, v), "height"),
}
NOT_POSITIVE = [0, 0.0, -1.0, -np.inf, np.inf, np.nan, "300", None, True, [300.0]]


@pytest.mark.parametrize("fn_name", CONVERSIONS)
@pytest.mark.parametrize("value", NOT_POSITIVE, ids=repr)
def test_sizes_scales_and_focals_must_be_positive(fn_name, value):
    fn, arg = CONVERSIONS[fn_name]
    with pytest.raises(ValueError, match=f"{arg} must be (a )?positive"):
        fn(value)


@pytest.mark.parametrize("fn_name", CONVERSIONS)
def test_positive_numbers_of_every_type_are_accepted(fn_name):
    fn, _ = CONVERSIONS[fn_name]
    results = [fn(v) for v in (320, 320.0, np.float32(320), np.int64(320))]
    assert all(repr(r) == repr(results[0]) for r in results)


def test_principal_point_and_model_are_checked():
    with pytest.raises(ValueError, match="principal_point must be finite"):
        Normalization.from_image_size(640, 480, (np.nan, 240.0))
    with pytest.raises(ValueError, match="principal_point must be finite"):
        Normalization.from_image_size(640, 480, (320.0, np.inf))
    with pytest.raises(ValueError, match="model must be 'SIMPLE_DIVISION' or 'DIVISION'"):
        division.camera_from_lambda(-0.2, 300.0, 640, 480, model="OPENCV_FISHEYE")
    for lam in (np.nan, np.inf, -np.inf):
        with pytest.raises(ValueError, match="lambda_n must be finite"):
            division.camera_from_lambda(lam, 300.0, 640, 480)


def test_lambda_from_camera_refuses_cameras_it_cannot_describe():
    import pycolmap

    pinhole = pycolmap.Camera(model="SIMPLE_PINHOLE", width=640, height=480, params=[300.0, 320.0, 240.0])
    with pytest.raises(ValueError, match="camera model must be SIMPLE_DIVISION or DIVISION"):
        division.lambda_from_camera(pinhole)
    skewed = pycolmap.Camera(model="DIVISION", width=640, height=480, params=[300.0, 330.0, 320.0, 240.0, -0.1])
    with pytest.raises(ValueError, match="fx=300.0 != fy=330.0"):
        division.lambda_from_camera(skewed)
    no_focal = pycolmap.Camera(model="SIMPLE_DIVISION", width=640, height=480, params=[0.0, 320.0, 240.0, -0.1])
    with pytest.raises(ValueError, match="focal must be positive"):
        division.lambda_from_camera(no_focal)


# ------------------------------------------------------------------ synthetic


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(num_points=0), "num_points must be at least 1"),
        (dict(num_points=-5), "num_points must be at least 1"),
        (dict(inlier_ratio=-0.1), r"inlier_ratio must be in \[0, 1\]"),
        (dict(inlier_ratio=np.nan), r"inlier_ratio must be in \[0, 1\]"),
        (dict(noise_px=-0.5), "noise_px must be non-negative"),
        (dict(image_size=(0, 480)), "width must be positive"),
        (dict(image_size=(640, -480)), "height must be positive"),
        (dict(cube_distance=-5.0), "cube_distance must be positive"),
    ],
)
def test_make_two_view_refuses_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        synthetic.make_two_view(**{"num_points": 20, **kwargs})


def test_minimal_instances_refuses_bad_arguments_and_allows_empty():
    with pytest.raises(ValueError, match="num_points must be at least 1"):
        synthetic.minimal_instances(0, 3)
    with pytest.raises(ValueError, match="noise_px must be non-negative"):
        synthetic.minimal_instances(9, 3, noise_px=-1.0)
    x1s, x2s, gts = synthetic.minimal_instances(9, 0)
    assert x1s.shape == x2s.shape == (0, 9, 2) and gts == []


# ------------------------------------------------------------------ estimate_two_view

ESTIMATOR_SOLVERS = [(model, name) for name, spec in solvers.SOLVERS.items() for model, (_, e, one) in MODELS.items()
                     if (e, one) == (spec.essential, spec.single_lambda)]
FOCAL = SCALE  # the scenes of tests/adversarial.py have focal 1 in normalized units


@pytest.fixture(scope="module")
def pixels():
    x1, x2 = scene(60, np.random.default_rng(5), noise=0.3 / SCALE)
    centre = np.array(IMAGE_SIZE) / 2
    return np.round(x1 * SCALE + centre), np.round(x2 * SCALE + centre)


def estimate(x1, x2, size=IMAGE_SIZE, **kwargs):
    options = dict(solver="f_l1l2_16pt", max_iterations=40, min_iterations=40, seed=3)
    return estimate_two_view(x1, x2, size, **{**options, **kwargs})


def summary(res):
    return (res.success, res.lambda1, res.lambda2, res.num_inliers, res.inlier_mask.tobytes(),
            None if res.F is None else res.F.tobytes())


def test_estimator_accepts_every_numeric_form(pixels):
    x1, x2 = pixels
    expected = summary(estimate(x1, x2))
    v1, v2 = float_variants(x1), float_variants(x2)
    for form in v1:
        assert summary(estimate(v1[form], v2[form])) == expected, form
    assert summary(estimate(x1, x2, size=[640.0, np.int64(480)])) == expected


@pytest.mark.parametrize(
    "bad, problem",
    [
        (None, r"must be an \(N, 2\) array"),
        (np.zeros((60, 3)), r"must be an \(N, 2\) array"),
        (np.zeros((1, 60, 2)), r"must be an \(N, 2\) array"),
        ([["x", "y"]] * 60, r"must be an \(N, 2\) array of numbers"),
        ([[1.0, 2.0], [3.0]] * 30, r"must be an \(N, 2\) array of numbers"),
        (np.where(np.arange(60)[:, None] == 17, np.nan, 1.0) * np.ones((60, 2)), "contains a non-finite value .* row 17"),
        (np.full((60, 2), -np.inf), "contains a non-finite value .* row 0"),
    ],
)
@pytest.mark.parametrize("which", ["x1_px", "x2_px"])
def test_estimator_refuses_bad_points(pixels, which, bad, problem):
    args = dict(zip(("x1_px", "x2_px"), pixels))
    args[which] = bad
    with pytest.raises(ValueError, match=f"{which} {problem}"):
        estimate(args["x1_px"], args["x2_px"])


@pytest.mark.parametrize("model, solver", ESTIMATOR_SOLVERS)
def test_estimator_needs_enough_matching_points(pixels, model, solver):
    need = max(solvers.SOLVERS[solver].num_points, 8)
    x1, x2 = pixels
    focal = {"focal1": FOCAL} if MODELS[model][1] else {}
    for n in (0, 1, need - 1):
        with pytest.raises(ValueError, match=f"x1_px must have at least {need} points, got {n}"):
            estimate(x1[:n], x2[:n], model=model, solver=solver, **focal)
    with pytest.raises(ValueError, match="x1_px and x2_px must have the same number of points, got 60 and 59"):
        estimate(x1, x2[:-1], model=model, solver=solver, **focal)


@pytest.mark.parametrize(
    "case",
    ["all_identical", "all_zero", "half_duplicated", "outside_image", "negative_pixels", "shuffled_matches"],
)
def test_estimator_answers_degenerate_but_valid_input(pixels, case):
    x1, x2 = pixels
    n = len(x1)
    x1, x2 = {
        "all_identical": (np.tile(x1[:1], (n, 1)), np.tile(x2[:1], (n, 1))),
        "all_zero": (np.zeros((n, 2)), np.zeros((n, 2))),
        "half_duplicated": (np.vstack([x1[: n // 2]] * 2), np.vstack([x2[: n // 2]] * 2)),
        "outside_image": (x1 + 5000.0, x2 - 5000.0),
        "negative_pixels": (-x1, -x2),
        "shuffled_matches": (x1, x2[np.random.default_rng(0).permutation(n)]),
    }[case]
    res = estimate(x1, x2)
    assert res.inlier_mask.shape == (n,) and res.num_inliers == res.inlier_mask.sum()
    if case in ("all_identical", "all_zero"):
        assert not res.success and res.F is None
    if res.success:
        assert np.all(np.isfinite(res.F)) and np.isfinite(res.lambda1) and np.isfinite(res.lambda2)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(size=(0, 480)), r"image_size1\[0\] \(width\) must be positive"),
        (dict(size=(640, -1)), r"image_size1\[1\] \(height\) must be positive"),
        (dict(size=(640, np.nan)), r"image_size1\[1\] \(height\) must be positive"),
        (dict(size=(640, 480, 3)), r"image_size1 must be a \(width, height\) pair"),
        (dict(size="640x480"), r"image_size1 must be a \(width, height\) pair"),
        (dict(size=None), r"image_size1 must be a \(width, height\) pair"),
        (dict(image_size2=(640, 0)), r"image_size2\[1\] \(height\) must be positive"),
        (dict(image_size2=(-640, 480)), r"image_size2\[0\] \(width\) must be positive"),
        (dict(focal1=0.0), "focal1 must be positive"),
        (dict(focal1=-300.0), "focal1 must be positive"),
        (dict(focal1=np.inf), "focal1 must be positive"),
        (dict(focal1=300.0, focal2=np.nan), "focal2 must be positive"),
        (dict(focal2=300.0), "focal2 given without focal1"),
        (dict(model="e_l", solver=None), "focal1 is required"),
        (dict(principal_point1=(np.nan, 240.0)), "principal_point1 must be finite"),
        (dict(principal_point2=(320.0, np.inf)), "principal_point2 must be finite"),
        (dict(lambda_range=(0.5, -0.5)), "lambda_range must be a finite interval"),
        (dict(lambda_range=(0.0, 0.0)), "lambda_range must be a finite interval"),
        (dict(lambda_range=(-np.inf, 1.0)), "lambda_range must be a finite interval"),
        (dict(lambda_range=(-1.0, np.nan)), "lambda_range must be a finite interval"),
        (dict(lambda_range=(-1.0, 0.0, 1.0)), r"lambda_range must be a \(low, high\) pair"),
        (dict(lambda_range=-1.0), r"lambda_range must be a \(low, high\) pair"),
        (dict(threshold_px=-1.0), "threshold_px must be positive"),
        (dict(threshold_px=np.inf), "threshold_px must be positive"),
        (dict(max_iterations=0), "max_iterations must be an integer >= 1"),
        (dict(max_iterations=10.0), "max_iterations must be an integer >= 1"),
        (dict(min_iterations=-1), "min_iterations must be an integer >= 0"),
        (dict(min_inliers=-1), "min_inliers must be an integer >= 0"),
        (dict(voting_samples=0), "voting_samples must be an integer >= 1"),
        (dict(voting_bandwidth=-0.1), "voting_bandwidth must be positive"),
        (dict(voting_grid_step=0.0), "voting_grid_step must be positive"),
        (dict(seed=-3), "seed must be an integer >= 0"),
        (dict(seed=True), "seed must be an integer >= 0"),
        (dict(success_probability=0.0), r"success_probability must be in \(0, 1\)"),
        (dict(success_probability=np.nan), r"success_probability must be in \(0, 1\)"),
        (dict(model="F"), "model must be one of f_l1l2, f_l, e_l"),
        (dict(solver="f_l1l2_7pt"), "solver must be one of"),
        (dict(method="lmeds"), "method must be one of ransac, kernel_voting"),
        (dict(scoring="lo"), "scoring must be 'msac' or 'ransac'"),
    ],
)
def test_estimator_refuses_bad_options(pixels, kwargs, match):
    size = kwargs.pop("size", IMAGE_SIZE)
    with pytest.raises(ValueError, match=match):
        estimate(*pixels, size, **kwargs)


@pytest.mark.parametrize("model, solver", ESTIMATOR_SOLVERS)
def test_estimator_refuses_solvers_of_another_model(pixels, model, solver):
    for other in MODELS:
        if other != model:
            with pytest.raises(ValueError, match=f"solver '{solver}' does not solve model '{other}'"):
                estimate(*pixels, model=other, solver=solver, focal1=FOCAL)


def test_result_methods_validate_their_arguments(pixels):
    res = estimate(*pixels, max_iterations=200, min_iterations=100)
    assert res.success
    with pytest.raises(ValueError, match="image must be 1 or 2"):
        res.lambda_px(image=3)
    with pytest.raises(ValueError, match="focal must be positive"):
        res.colmap_k(0.0)
    with pytest.raises(ValueError, match="x2_px must have|x1_px and x2_px must have the same number"):
        res.distances(pixels[0], pixels[1][:-1])
    with pytest.raises(ValueError, match="x1_px contains a non-finite value"):
        res.distances(np.full((3, 2), np.nan), pixels[1][:3])
    failed = estimate(np.zeros((20, 2)), np.zeros((20, 2)))
    with pytest.raises(ValueError, match="no model"):
        failed.distances(*pixels)


def test_focal_and_essential_helpers_validate_their_arguments(pixels):
    norm = Normalization.from_image_size(*IMAGE_SIZE)
    F = estimate(*pixels, max_iterations=200, min_iterations=100).F
    for bad in (np.eye(2), np.full((3, 3), np.nan), [[1.0, 2.0, 3.0]]):
        with pytest.raises(ValueError, match="F must be a finite 3x3 array"):
            focal_from_F(bad, norm)
        with pytest.raises(ValueError, match="F must be a finite 3x3 array"):
            essential_from_F(bad, FOCAL, FOCAL, norm, norm)
    for bad_range in [(0.0, 5.0), (-1.0, 5.0)]:
        with pytest.raises(ValueError, match="search_range must be positive"):
            focal_from_F(F, norm, search_range=bad_range)
    with pytest.raises(ValueError, match="search_range must be a finite interval"):
        focal_from_F(F, norm, search_range=(5.0, 1.0))
    with pytest.raises(ValueError, match="focal1 must be positive"):
        essential_from_F(F, 0.0, FOCAL, norm, norm)
    with pytest.raises(ValueError, match="focal2 must be positive"):
        essential_from_F(F, FOCAL, -1.0, norm, norm)


# ------------------------------------------------------------------ found by fuzzing: each once passed silently or hung


def test_inputs_that_once_passed_silently_or_hung():
    p = synthetic.make_two_view(200, inlier_ratio=0.8, lambda1=-0.2, noise_px=0.5, seed=1)
    n = Normalization.from_image_size(1000, 1000)
    F = p.F

    with pytest.raises(ValueError, match="focal1 must be between"):
        essential_from_F(F, 1e300, 1e300, n, n)  # numpy's SVD looped forever on the inf product
    with pytest.raises(ValueError, match="focal1 must be between"):
        estimate_two_view(p.x1_px, p.x2_px, (1000, 1000), model="e_l", focal1=1e-300)
    with pytest.raises(ValueError, match="max_iterations must be an integer"):
        estimate_two_view(p.x1_px, p.x2_px, (1000, 1000), max_iterations=2**40)
    with pytest.raises(ValueError, match=r"principal_point1 must be an \(x, y\) pair"):
        estimate_two_view(p.x1_px, p.x2_px, (1000, 1000), principal_point1=(1, 2, 3))
    with pytest.raises(ValueError, match="lam must be finite"):
        division.lift([[0.5, 0.5]], np.nan)
    with pytest.raises(ValueError, match="x1 must be real"):
        solvers.f_l_9pt(np.zeros((9, 2), complex), np.zeros((9, 2)))
    with pytest.raises(ValueError, match="x1 must be an"):
        solvers.f_l_9pt([["a", "b"]] * 9, np.zeros((9, 2)))
    with pytest.raises(ValueError, match="noise_px must be non-negative and finite"):
        synthetic.make_two_view(10, noise_px=np.inf)
    with pytest.raises(ValueError, match="scale must be positive"):
        Normalization((0.0, 0.0), 0.0)
    with pytest.raises(ValueError, match="width must be a whole number"):
        division.camera_from_lambda(-0.1, 50, 64.7, 48)
    with pytest.raises(ValueError, match="axis must be a non-zero"):
        synthetic.rotation_matrix([0, 0, 0], 0.3)
