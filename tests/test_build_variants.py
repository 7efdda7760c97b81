"""The lean default build (issue 14, item 11): the benchmark-only solver
variants are compiled only with the CMake option RADIALINIT_BENCHMARK_VARIANTS=ON,
and asking for one that is not built says how to build it. (The variants
themselves are tested in C++, cpp/tests/test_variants.cpp, in CI's ctest build
that has them.)"""

from __future__ import annotations

import numpy as np
import pytest

from radialinit import _core, solvers

PUBLIC = ["f_l1l2_9pt", "f_l1l2_16pt", "f_l1l2_12pt", "f_l_9pt", "e_l_6pt", "f_l_8pt"]
VARIANTS = ["f_l1l2_9pt_unscaled", "f_l1l2_9pt_small", "f_l1l2_9pt_std", "e_l_6pt_unpolished", "e_l_6pt_std", "e_l_6pt_tuned",
            "e_l_6pt_seed", "f_l_8pt_unscaled", "f_l_8pt_unpolished", "f_l_8pt_std", "f_l_8pt_chart33",
            "f_l_8pt_chart32", "f_l1l2_9pt_chart33", "f_l1l2_9pt_small_chart32", "f_l1l2_9pt_stable_chart32", "e_l_6pt_chart33",
            "e_l_6pt_chart32", "e_l_6pt_small_chart32", "e_l_6pt_both_chart32", "e_l_6pt_box",
            "e_l_6pt_box_chart33", "f_l1l2_9pt_seed",
            "f_l_8pt_box"]


def test_the_table_is_the_public_solvers_plus_the_variants_if_built():
    assert solvers.BENCHMARK_VARIANTS_BUILT is bool(_core.BENCHMARK_VARIANTS)
    assert all(not solvers.is_benchmark_variant(n) for n in PUBLIC)
    assert all(solvers.is_benchmark_variant(n) for n in VARIANTS)
    expected = PUBLIC + (VARIANTS if solvers.BENCHMARK_VARIANTS_BUILT else [])
    assert sorted(solvers.SOLVERS) == sorted(expected)
    assert sorted(row[0] for row in _core.SOLVER_TABLE) == sorted(expected)


@pytest.mark.parametrize("name", ["f_l1l2_9pt_std", "e_l_6pt_seed"])
def test_a_variant_is_usable_if_built_and_explained_if_not(name):
    hint = r"RADIALINIT_BENCHMARK_VARIANTS=ON.*pip install \. -Ccmake\.define\.RADIALINIT_BENCHMARK_VARIANTS=ON"
    x = np.random.default_rng(0).random((1, solvers.SOLVERS[name.rsplit("_", 1)[0]].num_points, 2))
    if solvers.BENCHMARK_VARIANTS_BUILT:  # a benchmark build: the variants work as any solver
        solvers.require(["f_l1l2_9pt", name])
        assert solvers.batch(name, x, x)[0].shape == (1,) and callable(getattr(solvers, name))
        return
    # The default build (pip install ., what CI tests): not there, and the error says how to build it.
    assert not hasattr(_core, name) and not hasattr(_core, name + "_batch")
    with pytest.raises(ValueError, match=f"unknown solver '{name}'.*" + hint):
        solvers.require(["f_l1l2_9pt", name])
    with pytest.raises(ValueError, match=hint):
        solvers.batch(name, x, x)
    with pytest.raises(AttributeError, match=hint):
        getattr(solvers, name)
    solvers.require(PUBLIC)  # no error


def test_an_unknown_name_that_is_no_variant_gets_no_build_hint():
    with pytest.raises(ValueError, match="unknown solver 'nope'") as e:
        solvers.require("nope")
    assert "RADIALINIT_BENCHMARK_VARIANTS" not in str(e.value)
    with pytest.raises(AttributeError):
        solvers.nope  # noqa: B018
