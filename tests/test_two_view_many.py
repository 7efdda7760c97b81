"""radialinit.two_view.estimate_two_view_many: many pairs on C++ threads with
the GIL released, each result bit-identical to the single call."""

import threading
import time

import numpy as np
import pytest

from radialinit import _core
from radialinit.solvers import SOLVERS
from radialinit.synthetic import make_two_view
from radialinit.two_view import estimate_two_view, estimate_two_view_many


def _problem(data_seed, num, model, shift=(0.0, 0.0), size=(1000, 1000), **kwargs):
    p = make_two_view(num, inlier_ratio=0.8, lambda1=-0.2, lambda2=-0.3 if model == "f_l1l2" else None,
                      noise_px=0.5, image_size=size, seed=data_seed)
    shift = np.asarray(shift)
    d = dict(x1_px=p.x1_px + shift, x2_px=p.x2_px, image_size1=size, model=model, **{"seed": data_seed, **kwargs})
    if shift.any():
        d["principal_point1"] = (size[0] / 2 + shift[0], size[1] / 2 + shift[1])
    return d


def _mixed_problems():
    probs = [
        _problem(1, 300, "f_l1l2", solver="f_l1l2_16pt", max_iterations=400),
        _problem(2, 200, "f_l", solver="f_l_9pt", shift=(25.0, -10.0), max_iterations=400),
        _problem(3, 400, "f_l1l2", solver="f_l1l2_12pt", size=(1200, 800), max_iterations=300,
                 lambda_range=(-0.8, 0.5)),
        _problem(4, 250, "f_l", solver="f_l_9pt", focal1=500.0, threshold_px=1.5, max_iterations=400),
        _problem(5, 300, "f_l1l2", solver="f_l1l2_12pt", method="kernel_voting", max_iterations=200),
        _problem(6, 150, "f_l1l2", solver="f_l1l2_16pt", shift=(-40.0, 15.0), image_size2=(1000, 1000),
                 max_iterations=300, seed=77),
    ]
    if "f_l1l2_9pt" in SOLVERS:
        probs.append(_problem(7, 200, "f_l1l2", solver="f_l1l2_9pt", max_iterations=40))
    if "f_l_8pt" in SOLVERS:
        probs.append(_problem(8, 200, "f_l", max_iterations=200))
    return probs


def _assert_same(a, b):
    assert a.success == b.success and a.solver == b.solver and a.method == b.method
    assert a.lambda1 == b.lambda1 and a.lambda2 == b.lambda2  # bit-identical
    np.testing.assert_array_equal(a.inlier_mask, b.inlier_mask)
    assert a.num_inliers == b.num_inliers and a.num_iterations == b.num_iterations
    assert a.num_models == b.num_models and a.num_local_opt == b.num_local_opt
    for name in ("F", "E", "R", "t", "vote_density", "vote_peaks", "vote_roots"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if x is not None:
            np.testing.assert_array_equal(x, y, err_msg=name)
    assert a.normalization1 == b.normalization1 and a.normalization2 == b.normalization2


@pytest.fixture(scope="module")
def mixed():
    probs = _mixed_problems()
    return probs, [estimate_two_view(**p) for p in probs]


@pytest.mark.parametrize("num_threads", [1, 2, 4])
def test_equal_to_single_calls_for_any_thread_count(mixed, num_threads):
    probs, singles = mixed
    assert sum(r.success for r in singles) >= len(singles) - 1
    batch = estimate_two_view_many(probs, num_threads=num_threads)
    assert len(batch) == len(probs)
    for a, b in zip(batch, singles):
        _assert_same(a, b)
    assert all(r.runtime_s > 0 for r in batch)


def test_all_cores_default_and_shared_kwargs(mixed):
    probs, singles = mixed
    shared = dict(max_iterations=250, threshold_px=1.2)
    own = [{k: v for k, v in p.items() if k not in shared} for p in probs[:3]]
    own[1]["threshold_px"] = 0.8  # a problem's own entry beats the shared one
    batch = estimate_two_view_many(own, **shared)
    for p, r in zip(own, batch):
        _assert_same(r, estimate_two_view(**{**shared, **p}))
    assert batch[0].threshold_px == 1.2 and batch[1].threshold_px == 0.8


def test_empty_list():
    assert estimate_two_view_many([]) == []
    assert estimate_two_view_many([], num_threads=4) == []


def test_bad_problem_raises_naming_its_index():
    good = _problem(1, 60, "f_l1l2", solver="f_l1l2_16pt", max_iterations=20)
    bad_points = dict(good, x2_px=np.full((60, 2), np.nan))
    cases = [
        (bad_points, r"problems\[2\]: x2_px contains a non-finite"),
        (dict(good, solver="f_l_9pt"), r"problems\[2\]: solver 'f_l_9pt' does not solve"),
        (dict(good, seed=-3), r"problems\[2\]: seed"),
        (dict(good, colour="red"), r"problems\[2\]: .*colour"),
        ({k: v for k, v in good.items() if k != "x2_px"}, r"problems\[2\]: .*x2_px"),
        ("not a dict", r"problems\[2\] must be a dict"),
    ]
    for bad, match in cases:
        with pytest.raises(ValueError, match=match):
            estimate_two_view_many([good, good, bad, good], num_threads=2)
    with pytest.raises(ValueError, match="num_threads"):
        estimate_two_view_many([good], num_threads=0)
    with pytest.raises(ValueError, match="sequence of dicts"):
        estimate_two_view_many(good)
    with pytest.raises(TypeError, match="colour"):
        estimate_two_view_many([good], colour="red")


def _core_args(problem):
    """The argument tuple of _core.estimate_two_view for a problem (via the wrapper's checks)."""
    from radialinit.two_view import _SIGNATURE, _prepare

    bound = _SIGNATURE.bind(**problem)
    bound.apply_defaults()
    return _prepare(**bound.arguments).core_args


@pytest.mark.parametrize("num_threads", [1, 2])
def test_core_errors_in_workers_name_the_lowest_index(num_threads):
    good = _core_args(_problem(1, 60, "f_l1l2", solver="f_l1l2_16pt", max_iterations=20))
    bad_method = good[:3] + ("lmeds",) + good[4:]
    bad_range = good[:7] + ((1.0, -1.0),) + good[8:]
    with pytest.raises(ValueError, match=r"problems\[1\]: method must be"):
        _core.estimate_two_view_many([good, bad_method, good, bad_range, good], num_threads)
    with pytest.raises(ValueError, match=r"problems\[3\]: lambda_range"):
        _core.estimate_two_view_many([good, good, good, bad_range, good], num_threads)
    with pytest.raises(ValueError, match=r"problems\[1\]: expected a tuple of the 24 arguments"):
        _core.estimate_two_view_many([good, good[:5]], num_threads)
    with pytest.raises(ValueError, match=r"problems\[0\]: x1 and x2 must have the same number"):
        _core.estimate_two_view_many([(good[0], good[1][:-1]) + good[2:]], num_threads)
    assert len(_core.estimate_two_view_many([good] * 3, num_threads)) == 3


def test_gil_is_released_during_the_computation():
    """A Python thread keeps running while the batch computes (one C++ thread)."""
    probs = [_problem(s, 500, "f_l1l2", solver="f_l1l2_16pt", max_iterations=6000, min_iterations=6000)
             for s in range(4)]
    done = threading.Event()
    out = []

    def run():
        out.extend(estimate_two_view_many(probs, num_threads=1))
        done.set()

    ticks = []
    th = threading.Thread(target=run)
    t0 = time.perf_counter()
    th.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    th.join()
    total = time.perf_counter() - t0
    assert len(out) == 4 and total > 0.2
    gaps = np.diff([t0] + ticks)
    assert gaps.max() < 0.5 * total, (gaps.max(), total)
