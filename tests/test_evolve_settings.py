"""A run's state and error (tether.evolve.settings): a stepper started from a state made
by hand (as a study restarts a run from a snapshot) steps on from its time; a shape that
is not finite is an EvolveError, not a silent result."""
import numpy as np
import pytest

from tether.evolve.frame import Frame
from tether.evolve.initial import initial_state
from tether.evolve.settings import EvolveError, EvolveSettings, EvolveState
from tether.evolve.spectral import basis
from tether.evolve.stepper import Evolver


def test_a_stepper_from_a_state_made_by_hand_steps_on_from_its_time():
    s = EvolveSettings(N=32)
    start = initial_state(0.93, "prolate", s)
    state = EvolveState(r=start.r.copy(), z=start.z.copy(), t=0.5, dt=1e-3)
    assert state.N == 32 and state.steps == 0
    ev = Evolver(0.93, 100.0, state, s)
    while state.t < 0.502 * (1 - 1e-12):
        ev.step(0.502)
    assert state.t == pytest.approx(0.502, abs=1e-12) and state.steps >= 2
    # the prolate spheroid at Bo = 100 sinks (U < 0) and its centroid moves with it
    assert ev.history["velocity"][-1] < 0 and state.z_offset < 0


def test_a_shape_that_is_not_finite_is_an_evolve_error():
    s = EvolveSettings(N=32)
    start = initial_state(0.93, "prolate", s)
    r = start.r.copy()
    r[5] = np.nan
    with pytest.raises(EvolveError, match="non-finite node coordinates"):
        Frame(basis(32), r, start.z, 100.0, 0.0)
    ev = Evolver(0.93, 100.0, EvolveState(r=r, z=start.z.copy()), s)
    with pytest.raises(EvolveError, match="non-finite"):
        ev.step(1.0)
