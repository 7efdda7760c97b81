"""The generic solver binding layer (bindings/bind_solvers.cpp, solvers.py), for
every solver in the C++ table: bad input raises ValueError naming the argument,
any finite input gives finite output, the batch entry point agrees with the
single-instance one."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from radialinit import _core, solvers, synthetic

NAMES = list(solvers.SOLVERS)


def sample(name: str, count: int = 1, num_points: int | None = None, seed: int = 0):
    spec = solvers.SOLVERS[name]
    x1s, x2s, _ = synthetic.minimal_instances(
        num_points or spec.num_points, count, lambda1=-0.3, lambda2=-0.1, calibrated=spec.essential, seed=seed
    )
    return x1s, x2s


def solve(name, x1, x2):
    return getattr(solvers, name)(x1, x2)


def as_tuples(sols):
    return [(s.M.tolist(), s.lambda1, s.lambda2) for s in sols]


@pytest.mark.parametrize("name", NAMES)
def test_lists_and_non_contiguous_arrays_are_accepted(name):
    x1s, x2s = sample(name)
    x1, x2 = x1s[0], x2s[0]
    expected = as_tuples(solve(name, x1, x2))
    assert expected, "the sample has a solution"
    wide = np.zeros((len(x1), 4))
    wide[:, ::2] = x1
    variants = [
        (x1.tolist(), x2.tolist()),
        (np.asfortranarray(x1), np.asfortranarray(x2)),
        (wide[:, ::2], x2),
        (np.repeat(x1, 2, axis=0)[::2], np.repeat(x2, 2, axis=0)[::2]),
    ]
    for a, b in variants:
        assert as_tuples(solve(name, a, b)) == expected


@pytest.mark.parametrize("name", NAMES)
def test_wrong_shape_names_the_argument(name):
    x1s, x2s = sample(name)
    for which in ("x1", "x2"):
        for shape in [(9, 3), (9,), (9, 2, 1), (2, 9)]:
            args = {"x1": x1s[0], "x2": x2s[0], which: np.zeros(shape)}
            with pytest.raises(ValueError, match=rf"{which} must be an \(N, 2\) array"):
                solve(name, args["x1"], args["x2"])


@pytest.mark.parametrize("name", NAMES)
def test_point_count_is_checked(name):
    spec = solvers.SOLVERS[name]
    x1s, x2s = sample(name, num_points=spec.num_points + 3)
    x1, x2 = x1s[0], x2s[0]
    n = spec.num_points
    with pytest.raises(ValueError, match=rf"x1 must have (at least|exactly) {n} points, got {n - 1}"):
        solve(name, x1[: n - 1], x2[: n - 1])
    with pytest.raises(ValueError, match="x1 and x2 must have the same number of points"):
        solve(name, x1[:n], x2[: n + 1])
    if spec.least_squares:
        assert len(solve(name, x1, x2)) >= 1
    else:
        with pytest.raises(ValueError, match=rf"x1 must have exactly {n} points, got {n + 3}"):
            solve(name, x1, x2)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("which", ["x1", "x2"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_names_argument_and_row(name, which, bad):
    x1s, x2s = sample(name)
    args = {"x1": x1s[0].copy(), "x2": x2s[0].copy()}
    args[which][3, 1] = bad
    with pytest.raises(ValueError, match=rf"{which} contains a non-finite value .* row 3"):
        solve(name, args["x1"], args["x2"])


@pytest.mark.parametrize("name", NAMES)
def test_batch_matches_single_calls(name):
    spec = solvers.SOLVERS[name]
    x1s, x2s = sample(name, count=5, seed=1)
    counts, mats, lams = solvers.batch(name, x1s, x2s)
    assert counts.shape == (5,)
    assert mats.shape == (5, spec.max_solutions, 3, 3) and lams.shape == (5, spec.max_solutions, 2)
    for b in range(5):
        single = solve(name, x1s[b], x2s[b])
        assert counts[b] == len(single)
        for k, s in enumerate(single):
            np.testing.assert_array_equal(mats[b, k], s.M)
            assert (lams[b, k, 0], lams[b, k, 1]) == (s.lambda1, s.lambda2)
        assert np.all(np.isnan(mats[b, counts[b]:])) and np.all(np.isnan(lams[b, counts[b]:]))
    empty = solvers.batch(name, x1s[:0], x2s[:0])
    assert [a.shape[0] for a in empty] == [0, 0, 0]


@pytest.mark.parametrize("name", NAMES)
def test_batch_validation(name):
    spec = solvers.SOLVERS[name]
    x1s, x2s = sample(name, count=2)
    n = spec.num_points
    cases = [
        ((x1s[0], x2s), r"x1s must be a \(B, N, 2\) array"),
        ((x1s, x2s[..., :1]), r"x2s must be a \(B, N, 2\) array"),
        ((x1s, x2s[:1]), "x1s and x2s must have the same shape"),
        ((x1s[:, :-1], x2s), "x1s and x2s must have the same shape"),
        ((x1s[:, :-1], x2s[:, :-1]), rf"x1s must have (at least|exactly) {n} points, got {n - 1}"),
    ]
    bad = x2s.copy()
    bad[1, 2, 0] = np.nan
    cases.append(((x1s, bad), "must be finite"))
    for (a, b), message in cases:
        with pytest.raises(ValueError, match=message):
            solvers.batch(name, a, b)
    batch_fortran = solvers.batch(name, np.asfortranarray(x1s), x2s.tolist())
    np.testing.assert_array_equal(batch_fortran[0], solvers.batch(name, x1s, x2s)[0])


def test_unknown_solver_name_lists_the_known_ones():
    with pytest.raises(ValueError, match="unknown solver 'nope'.*" + NAMES[0]):
        solvers.batch("nope", np.zeros((1, 9, 2)), np.zeros((1, 9, 2)))


def test_table_matches_the_module():
    for name, spec in solvers.SOLVERS.items():
        assert callable(getattr(_core, name)) and callable(getattr(_core, name + "_batch"))
        assert spec.num_points >= 1 and spec.max_solutions >= 1


def check_finite_output(name, x1, x2):
    sols = solve(name, x1, x2)
    assert len(sols) <= solvers.SOLVERS[name].max_solutions
    for s in sols:
        assert np.all(np.isfinite(s.M)) and np.isfinite(s.lambda1) and np.isfinite(s.lambda2)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize(
    "kind", ["zeros", "identical", "collinear", "same_radius", "swapped_copy", "huge", "tiny"]
)
def test_degenerate_finite_input_gives_finite_output(name, kind):
    n = solvers.SOLVERS[name].num_points
    x1s, x2s = sample(name)
    t = np.linspace(-0.9, 0.9, n)
    ring = np.column_stack([np.cos(3 * t), np.sin(3 * t)]) * 0.7
    x1, x2 = {
        "zeros": (np.zeros((n, 2)), np.zeros((n, 2))),
        "identical": (np.tile([0.3, -0.2], (n, 1)), np.tile([0.1, 0.4], (n, 1))),
        "collinear": (np.column_stack([t, 2 * t]), np.column_stack([t, -t])),
        "same_radius": (ring, ring[::-1]),
        "swapped_copy": (x1s[0], x1s[0]),
        "huge": (x1s[0] * 1e160, x2s[0] * 1e160),
        "tiny": (x1s[0] * 1e-160, x2s[0] * 1e-160),
    }[kind]
    check_finite_output(name, x1, x2)


@pytest.mark.parametrize("name", NAMES)
def test_random_finite_input_gives_finite_output(name):
    n = solvers.SOLVERS[name].num_points
    coords = arrays(np.float64, (n, 2), elements=st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False))

    @settings(max_examples=40, deadline=None, derandomize=True)
    @given(coords, coords)
    def run(x1, x2):
        check_finite_output(name, x1, x2)

    run()
