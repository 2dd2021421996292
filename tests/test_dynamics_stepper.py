"""The panel stepper (tether.dynamics.stepper): temporal order, conservation, the Bo = 0
relaxation, a stationary state kept, agreement with the Fourier-grid stepper."""
import pickle
from dataclasses import replace

import numpy as np
import pytest

from helpers import observed_order
from tether.dynamics import handover
from tether.dynamics.stepper import PanelSettings, PanelStepper
from tether.evolve.initial import initial_state
from tether.evolve.settings import EvolveSettings
from tether.evolve.stepper import Evolver


def run(delta, bond, t_end, settings, mesh_X=None):
    mesh, X = mesh_X or handover.from_spheroid(delta, settings)
    ps = PanelStepper(delta, bond, mesh, X, settings=settings)
    while ps.t < t_end - 1e-14:
        ps.step(t_end)
    return ps


@pytest.mark.slow
def test_bdf2_converges_at_second_order_in_time():
    """Fixed steps h, h/2, h/4 from the prolate spheroid (no mesh change in the window):
    the differences of U and of the shape between successive runs fall as h^2."""
    base = PanelSettings(max_order=2, mesh_tol=1e-6)
    runs = [run(0.93, 100.0, 2e-3, replace(base, fixed_dt=h)) for h in (4e-4, 2e-4, 1e-4)]
    assert len({ps.level.mesh.n_panels for ps in runs}) == 1
    U = [ps.diagnostics[-1]["centroid_velocity"] for ps in runs]
    R = [ps.level.nodes()[..., 0] for ps in runs]
    dU = [abs(U[0] - U[1]), abs(U[1] - U[2])]
    dR = [np.max(np.abs(R[0] - R[1])), np.max(np.abs(R[1] - R[2]))]
    assert observed_order([2.0, 1.0], dU) == pytest.approx(2.0, abs=0.25)
    assert observed_order([2.0, 1.0], dR) == pytest.approx(2.0, abs=0.25)


def test_area_and_volume_are_kept_and_the_dilation_vanishes_with_h():
    ps = run(0.93, 100.0, 2e-3, PanelSettings(mesh_tol=1e-6, tol=1e-5))
    for d in ps.diagnostics:
        assert abs(d["area_rel_error"]) < 1e-10 and abs(d["volume_rel_error"]) < 1e-10
    fine = run(0.93, 100.0, 2e-3, PanelSettings(mesh_tol=1e-6, tol=1e-7))
    # alpha = div_s w is the time discretisation's area defect: it falls with the steps
    assert abs(fine.diagnostics[-1]["dilation"]) < 0.2 * abs(ps.diagnostics[-1]["dilation"])


@pytest.mark.slow
def test_without_gravity_the_bending_energy_decreases():
    """Bo = 0: the prolate spheroid relaxes toward its Helfrich shape; the energy
    2 Int H^2 dA falls monotonically and the vesicle does not move."""
    ps = run(0.93, 0.0, 0.05, PanelSettings(mesh_tol=1e-8))
    energy = []
    for lv in ps.levels:
        nodes = lv.nodes()
        h = 0.5 * lv.mesh.h[:, None] * lv.X[-4]
        from tether.bie.quadrature import gauss_legendre
        w = gauss_legendre(lv.mesh.n)[1][None, :]
        energy.append(float(np.sum(2.0 * nodes[..., 3] ** 2 * 2 * np.pi * nodes[..., 0]
                                   * h * w)))
    assert np.all(np.diff(energy) < 0), energy
    # the front pole moves as the shape relaxes, the centroid does not (no net force): its
    # velocity is the time discretisation's error, small against the shape's velocities
    d = ps.diagnostics[-1]
    assert abs(d["centroid_velocity"]) < 1e-5 * abs(d["velocity"])


def test_a_stationary_state_stays_and_is_detected(pear_continuation):
    state, _ = pickle.loads(pear_continuation)
    ps = PanelStepper(0.93, 100.0, *handover.from_steady_state(state),
                      settings=PanelSettings(dt0=1.0))
    for _ in range(4):
        ps.step()
    assert ps.stationary
    assert ps.diagnostics[-1]["velocity"] == pytest.approx(state.velocity, rel=1e-9)
    assert ps.diagnostics[-1]["comoving"] < 1e-8 * abs(state.velocity)


@pytest.mark.slow
def test_agrees_with_the_fourier_grid_stepper_from_the_prolate_shape():
    """The first 0.004 time units of Fig. 1's case: two discretisations, two steppers, the
    same centroid velocity to 2e-4 relative (both at their error tolerances)."""
    delta, bond, t_end = 0.97, 490.0, 4e-3
    panels = run(delta, bond, t_end, PanelSettings(tol=1e-6))
    es = EvolveSettings(tol=1e-6, filter_order=16, scheme="ros34pw2")
    ev = Evolver(delta, bond, initial_state(delta, "prolate", es), es)
    while ev.state.t < t_end - 1e-14:
        ev.step(t_end)
    U_grid = ev.last_diag["velocity"]
    U_panels = panels.diagnostics[-1]["centroid_velocity"]
    assert U_panels == pytest.approx(U_grid, rel=2e-4)
    assert panels.diagnostics[-1]["area_rel_error"] < 1e-10
