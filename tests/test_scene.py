"""The scene: volume, area from the excess area, the (delta, bo) checks of every solver."""
import math

import numpy as np
import pytest

from tether import scene
from tether.evolve.run import evolve
from tether.steady.solve import solve_state


def test_volume_and_area():
    assert scene.VOLUME == 4.0 * math.pi / 3.0
    assert scene.area(0.93) == 4.0 * math.pi + 0.93


@pytest.mark.parametrize("delta, bo, word, accepted", [
    (0.0, 10.0, "delta", "(0, 3.5]"), (-0.5, 10.0, "delta", "(0, 3.5]"),
    (np.nan, 10.0, "delta", "(0, 3.5]"), (np.inf, 1.0, "delta", "(0, 3.5]"),
    (50.0, 10.0, "delta", "(0, 3.5]"), (scene.DELTA_MAX + 1e-12, 10.0, "delta", "(0, 3.5]"),
    (0.93, -1.0, "bo", "[0, 5000]"), (0.93, np.nan, "bo", "[0, 5000]"),
    (0.93, 1e9, "bo", "[0, 5000]"), (0.93, 5000.001, "bo", "[0, 5000]")])
def test_bad_case_names_the_parameter_and_the_range(delta, bo, word, accepted):
    with pytest.raises(ValueError, match=rf"^{word} ") as info:
        scene.check_case(delta, bo)
    assert accepted in str(info.value)


def test_range_ends_are_accepted():
    for delta, bo in ((scene.DELTA_MAX, 0.0), (1e-9, scene.BO_MAX), (0.3, 5000.0)):
        scene.check_case(delta, bo)
    assert scene.delta_range() == "(0, 3.5]" and scene.delta_range(True) == "[0, 3.5]"
    assert scene.bo_range() == "[0, 5000]"


def test_sphere_only_when_allowed():
    scene.check_case(0.0, 1.0, allow_sphere=True)
    with pytest.raises(ValueError, match="delta"):
        scene.check_case(-1e-3, 1.0, allow_sphere=True)


def test_both_solvers_use_the_same_wording():
    messages = []
    for solve in (solve_state, evolve):
        with pytest.raises(ValueError) as info:
            solve(0.93, -2.0)
        messages.append(str(info.value))
    assert messages[0] == messages[1] == \
        "bo (Bond number) must be a finite number in [0, 5000], got -2.0"


def test_the_largest_accepted_excess_area_is_solved_at_bo_0():
    # the end of the accepted range is a case the stationary solver reaches (measured: it
    # also converges at Delta = 3.9 and fails at 4, past which the prolate branch ends)
    from tether.steady.continuation import continuation

    state, _ = continuation(scene.DELTA_MAX, 0.0)
    assert state.delta == scene.DELTA_MAX and state.info["residual"] < 1e-8
