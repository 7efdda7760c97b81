"""radialinit._core.phase_profile, behind scripts/bench_phases.py: the phases of
the Gröbner solvers are timed, and only while a profile runs."""

import numpy as np
import pytest

from radialinit import _core, synthetic

PHASES = ("elimination", "chart_rule", "reduced_system", "fill", "lu", "basis", "eigenvalues",
          "root_recovery", "polish")


@pytest.mark.parametrize("name, points, calibrated", [("f_l_8pt", 8, False), ("e_l_6pt", 6, True),
                                                      ("f_l1l2_9pt", 9, False)])
def test_every_phase_of_a_groebner_solver_is_timed_within_the_total(name, points, calibrated):
    x1, x2, _ = synthetic.minimal_instances(points, 20, calibrated=calibrated, seed=3)
    seconds = _core.phase_profile(name, x1, x2)
    assert _core.PHASE_NAMES == PHASES
    assert set(seconds) == {*PHASES, "total"}
    for phase in ("elimination", "reduced_system", "fill", "lu", "basis", "eigenvalues", "polish"):
        assert seconds[phase] > 0.0, phase
    assert sum(seconds[p] for p in PHASES) <= seconds["total"]


def test_a_solver_without_a_template_has_no_phases_and_profiles_do_not_accumulate():
    x1, x2, _ = synthetic.minimal_instances(12, 20, seed=3)
    assert all(v == 0.0 for k, v in _core.phase_profile("f_l1l2_12pt", x1, x2).items() if k != "total")
    y1, y2, _ = synthetic.minimal_instances(8, 5, seed=4)
    one = _core.phase_profile("f_l_8pt", y1, y2)
    big1, big2 = np.repeat(y1, 40, axis=0), np.repeat(y2, 40, axis=0)
    _core.phase_profile("f_l_8pt", big1, big2)  # a larger batch between the two small ones
    again = _core.phase_profile("f_l_8pt", y1, y2)
    assert again["lu"] < 10 * one["lu"]


def test_a_bad_profile_call_raises():
    x1, x2, _ = synthetic.minimal_instances(8, 2, seed=3)
    with pytest.raises(ValueError, match="unknown solver"):
        _core.phase_profile("no_such_solver", x1, x2)
    with pytest.raises(ValueError, match="finite"):
        _core.phase_profile("f_l_8pt", np.full_like(x1, np.nan), x2)
