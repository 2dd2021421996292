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


@pytest.mark.parametrize("delta, bo, word", [
    (0.0, 10.0, "delta"), (-0.5, 10.0, "delta"), (np.nan, 10.0, "delta"),
    (np.inf, 1.0, "delta"), (0.93, -1.0, "bo"), (0.93, np.nan, "bo")])
def test_bad_case_names_the_parameter(delta, bo, word):
    with pytest.raises(ValueError, match=rf"^{word} "):
        scene.check_case(delta, bo)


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
    assert messages[0] == messages[1] == "bo (Bond number) must be >= 0, got -2.0"
