"""Why a grid run is not yet the stationary state (tether.dynamics.grid_diagnosis), on a
short run from the prolate spheroid at (0.93, 100), N = 64, and the stationary state
there."""
import pickle

import pytest

from tether.analysis.measure import measure, profile_from_state
from tether.dynamics import grid_diagnosis as gd
from tether.evolve.files import read_record
from tether.steady.files import read_attrs, write_state
from tether.steady.state import SteadySettings

from helpers import short_grid_run


@pytest.fixture(scope="module")
def case(tmp_path_factory, pear_continuation):
    d = tmp_path_factory.mktemp("grid_diagnosis")
    run, state = d / "run.h5", d / "state.h5"
    short_grid_run(run)
    pear, _ = pickle.loads(pear_continuation)
    write_state(state, pear, measure(profile_from_state(pear)), SteadySettings())
    return read_record(run), state


def test_the_dynamic_state_resolved_on_finer_grids(case):
    rec, _ = case
    now = gd.state_numbers(rec)
    assert now["time"] == rec.state.t and now["comoving"] > 1e-2    # far from stationary
    lines = []
    rows = gd.resampled_dynamic_state(rec, [64, 128], lines.append)
    assert [r["N"] for r in rows] == [64, 128] and len(lines) == 2
    assert rows[0]["velocity"] == pytest.approx(now["velocity"], rel=1e-12)
    # the same Fourier series on twice the nodes: U to rounding (measured 1e-13)
    assert rows[1]["velocity"] == pytest.approx(rows[0]["velocity"], rel=1e-10)
    assert rows[1]["comoving"] == pytest.approx(rows[0]["comoving"], rel=1e-2)


def test_the_stationary_state_is_a_fixed_point_on_the_grid(case):
    _, state = case
    U = read_attrs(state)["velocity"]
    rows = gd.steady_state_on_evolve_grids(str(state), 0.93, 100.0, [64, 128])
    # measured co-moving 7e-7 |U| at N = 64, 9e-11 at N = 128
    assert rows[1]["comoving"] < rows[0]["comoving"] < 1e-5
    assert rows[1]["velocity"] == pytest.approx(U, rel=1e-8)


def test_exact_transfer_onto_a_collocation_mesh(case):
    rec, state = case
    lines = []
    tr = gd.transfer_numbers(rec, 0.93, lines.append)
    assert len(lines) == 1 and lines[0].startswith("  transfer: ")
    # the shape transfers exactly: area, volume (measured 2e-9, 3e-9) and the geometric
    # equations' defects (measured <= 1e-10) ...
    assert abs(tr["area_error"]) < 1e-7 and abs(tr["volume_error"]) < 1e-7
    for comp in ("r", "z", "psi", "H"):
        assert tr["defects"][comp]["max_defect"] < 1e-8 * tr["defects"][comp]["max_rhs"]
    # ... while its traction is not the stationary one (the state is not stationary)
    assert tr["defects"]["Q"]["max_defect"] > 0.1 * tr["defects"]["Q"]["max_rhs"]
    assert tr["comoving_on_collocation_mesh"] == pytest.approx(
        gd.state_numbers(rec)["comoving"], rel=1e-2)
    # tether steady from it: at t = 0.004 its Newton iterations do not converge (from the
    # state at t = 0.01 they reach the stationary U); either way the outcome is said
    outcome = tr["steady_from_transfer"]
    assert outcome.startswith(("converged: U = ", "no convergence: shape Newton"))


def test_drift_per_unit_time():
    start = dict(time=0.0, velocity=-90.0, tether_length=2.0, daughter_radius=0.5,
                 tether_radius=0.03)
    end = dict(time=2.0, velocity=-91.0, tether_length=2.5, daughter_radius=0.5,
               tether_radius=0.02)
    rates = gd.drift(start, end)
    assert rates == pytest.approx(dict(velocity=-0.5, tether_length=0.25,
                                       daughter_radius=0.0, tether_radius=-0.005))
