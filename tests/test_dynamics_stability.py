"""Linear stability on the collocation panels (tether.dynamics.stability): a stable
spectrum that converges with the mesh and predicts the relaxation of the time stepper."""
import pickle
import numpy as np
import pytest

from tether.analysis.relaxation import e_folding_time
from tether.dynamics import handover, stability
from tether.dynamics.stepper import PanelSettings, PanelStepper
from tether.steady.continuation import continuation


@pytest.fixture(scope="module")
def pear(pear_continuation):
    state, _ = pickle.loads(pear_continuation)
    return state


@pytest.fixture(scope="module")
def pear_spectrum(pear):
    return stability.spectrum(pear.delta, pear.bond, *handover.from_steady_state(pear))


def test_the_pear_is_stable_and_its_spectrum_converges(pear, pear_spectrum):
    lam = pear_spectrum["eigenvalues"]
    assert np.all(lam.real < 0)
    coarse = stability.state_spectrum(pear, n=12, count=4)["eigenvalues"]
    assert np.allclose(coarse[:3], lam[:3], rtol=1e-2)


@pytest.mark.slow
def test_the_slowest_mode_sets_the_relaxation_of_the_time_stepper(pear, pear_spectrum):
    """From the stationary state at Bo = 110 put at Bo = 100, the panel stepper relaxes to
    the Bo = 100 state with the e-folding time -1 / lambda_slow of the linearisation."""
    slow = pear_spectrum["eigenvalues"][0]
    assert abs(slow.imag) < 1e-9
    tau = -1.0 / slow.real
    shifted, _ = continuation(0.93, 110.0, seed=pear)
    ps = PanelStepper(0.93, 100.0, *handover.from_steady_state(shifted),
                      settings=PanelSettings(tol=1e-7, dt0=1e-3))
    times, dist = [], []
    while ps.t < 8 * tau:
        ps.step()
        times.append(ps.t)
        dist.append(abs(ps.diagnostics[-1]["centroid_velocity"] / pear.velocity - 1.0))
    times, dist = np.array(times), np.array(dist)
    # from 4 tau on the next mode (lambda_2 / lambda_1 ~ 3) is down by exp(-8)
    late = times > 4 * tau
    measured = e_folding_time(times[late], dist[late])
    assert measured == pytest.approx(tau, rel=0.01)
