"""The pressure gauge of the time stepper's frame (tether.evolve.frame.PRESSURE_GAUGES):
a uniform normal traction c n drives no flow (S[n] = 0 on a closed surface), so neither the
hydrostatic reference height z_ref nor a uniform pressure may change the velocity, the
tension, the W-method's Jacobian or the stability spectrum."""
import numpy as np
import pytest

from tether.analysis.measure import measure, profile_from_state
from tether.evolve import stability as sb
from tether.evolve.frame import PRESSURE_GAUGES, Frame
from tether.evolve.initial import prolate_grid
from tether.evolve.spectral import basis
from tether.steady.files import write_state
from tether.steady.solve import solve_state
from tether.steady.state import SteadySettings

GAUGED = [g for g in PRESSURE_GAUGES if g != "none"]
# (z_ref, uniform normal traction) put into Df before the gauge: far from the centroid
# gauge in both, with the sizes of n . Df on the Fig. 1 tether (1e3-1e4)
SHIFTS = [(0.0, 0.0), (1.7, 0.0), (-3.1, 0.0), (0.0, 4.0e3), (2.2, -7.5e3)]


@pytest.fixture(scope="module")
def prolate():
    N = 48
    B = basis(N)
    r, z = prolate_grid(0.93, N)
    return B, r, z, 50.0


@pytest.mark.parametrize("pressure", GAUGED)
def test_velocity_tension_and_w_are_blind_to_z_ref_and_uniform_pressure(prolate, pressure):
    B, r, z, bond = prolate
    ref = Frame(B, r, z, bond, 0.0, pressure=pressure)
    U = abs(ref.diagnostics()["velocity"])
    W0 = ref.frozen_jacobian()
    for zref, shift in SHIFTS[1:]:
        fr = Frame(B, r, z, bond, zref, pressure=pressure, shift=shift)
        assert np.max(np.abs(fr.u - ref.u)) < 1e-10 * U, (zref, shift)
        assert abs(fr.diagnostics()["velocity"] - ref.diagnostics()["velocity"]) < 1e-10 * U
        assert np.max(np.abs(fr.gamma - ref.gamma)) < 1e-9 * np.max(np.abs(ref.gamma))
        assert np.max(np.abs(fr.frozen_jacobian() - W0)) < 1e-9 * np.max(np.abs(W0))


def test_without_a_gauge_z_ref_changes_w(prolate):
    # the check above can fail: with Df as given, Bo z_ref n moves W (the frozen kernel
    # keeps S[c dn] and drops the kernel derivative that cancels it), not the velocity
    B, r, z, bond = prolate
    a = Frame(B, r, z, bond, 0.0, pressure="none")
    b = Frame(B, r, z, bond, 1.7, pressure="none")
    U = abs(a.diagnostics()["velocity"])
    assert np.max(np.abs(a.u - b.u)) < 1e-10 * U
    Wa, Wb = a.frozen_jacobian(), b.frozen_jacobian()
    assert np.max(np.abs(Wa - Wb)) > 1e-4 * np.max(np.abs(Wa))


def test_gauge_conditions_hold(prolate):
    B, r, z, bond = prolate
    scale = {}
    for pressure in ("rear", "front", "mean"):
        fr = Frame(B, r, z, bond, 0.4, pressure=pressure, shift=123.0)
        p = fr.normal_traction()
        scale[pressure] = np.max(np.abs(p))
        cond = {"rear": p[-1], "front": p[0], "mean": fr.w_area @ p / np.sum(fr.w_area)}
        assert abs(cond[pressure]) < 1e-10 * scale[pressure], pressure
        # the Df used is F + shift n + T gamma: the shift is the uniform part it carries
        plain = Frame(B, r, z, bond, 0.4, pressure="none", shift=fr.shift)
        assert np.max(np.abs(plain.Df - fr.Df)) < 1e-9 * np.max(np.abs(fr.Df))
    # the subtracted single layer maps n to zero on the grid, exactly
    sub = Frame(B, r, z, bond, 0.0, pressure="subtracted")
    assert np.max(np.abs(sub.Sg @ sub.normal)) < 1e-13
    assert np.max(np.abs(sub.S_normal)) < 1e-8


@pytest.mark.parametrize("pressure", PRESSURE_GAUGES)
def test_frozen_jacobian_is_the_derivative_at_frozen_kernel(prolate, pressure):
    # Z = d(S Df)/dX with the single layer's kernel (and the subtraction's S_g n and n
    # factors) held at X and the tension and the gauge's shift held: central differences
    B, r, z, bond = prolate
    N = B.N
    fr = Frame(B, r, z, bond, 0.0, pressure=pressure)
    Z, _ = fr.jacobian()
    th = B.theta
    v = np.concatenate([np.sin(2 * th), 0.5 * np.cos(3 * th)]) * 1e-5
    from tether.evolve.mechanics import shape_terms

    def frozen(X):
        Df = shape_terms(B, X[:N], X[N:], fr.gamma, bond, 0.0, shift=fr.shift)["Df"]
        if pressure != "subtracted":
            return fr.S_plain @ Df
        t = shape_terms(B, X[:N], X[N:], np.zeros(N), 0.0, 0.0)
        n = np.concatenate([t["n_r"], t["n_z"]])
        p = Df[:N] * t["n_r"] + Df[N:] * t["n_z"]
        return fr.S_plain @ Df - (fr.S_plain @ n) * np.tile(p, 2)

    X0 = np.concatenate([r, z])
    cd = (frozen(X0 + v) - frozen(X0 - v)) / 2.0
    assert np.max(np.abs(Z @ v - cd)) < 1e-6 * np.max(np.abs(cd))


@pytest.mark.parametrize("pressure", PRESSURE_GAUGES)
def test_exact_jacobian_matches_differences_of_the_velocity_in_every_gauge(prolate, pressure):
    B, r, z, bond = prolate
    N = B.N
    lin = sb.linearise(B, r, z, bond, full=True, pressure=pressure)
    th = B.theta
    X0 = lin.X
    for v in (np.concatenate([np.sin(2 * th), 0.5 * np.cos(3 * th)]),
              np.concatenate([0.3 * np.sin(th), np.cos(2 * th)])):
        e = 1e-5
        Xp, Xm = X0 + e * v, X0 - e * v
        cd = (Frame(B, Xp[:N], Xp[N:], bond, 0.0, pressure=pressure).u
              - Frame(B, Xm[:N], Xm[N:], bond, 0.0, pressure=pressure).u) / (2 * e)
        assert np.max(np.abs(lin.J @ v - cd)) < 1e-4 * np.max(np.abs(cd))


@pytest.fixture(scope="module")
def pear(tmp_path_factory):
    settings = SteadySettings()
    state = solve_state(0.93, 20.0, settings=settings)
    path = tmp_path_factory.mktemp("gauge") / "pear.h5"
    write_state(path, state, measure(profile_from_state(state)), settings)
    return path


@pytest.mark.parametrize("pressure", GAUGED)
def test_stability_spectrum_is_blind_to_z_ref_and_uniform_pressure(pear, pressure):
    N = 64
    B, r, z, _ = sb.state_on_grid(pear, 0.93, N)
    ref = sb.shape_spectrum(sb.linearise(B, r, z, 20.0, pressure=pressure), 6)["eigenvalues"]
    for zref, shift in SHIFTS[1:]:
        lam = sb.shape_spectrum(sb.linearise(B, r, z, 20.0, pressure=pressure, zref=zref,
                                             shift=shift), 6)["eigenvalues"]
        assert np.max(np.abs(lam - ref)) < 1e-3, (zref, shift, lam[:2], ref[:2])


def test_without_a_gauge_z_ref_moves_the_leading_eigenvalue(pear):
    # what the gauge removes: the slowest eigenvalue of the pear follows z_ref
    N = 64
    B, r, z, _ = sb.state_on_grid(pear, 0.93, N)
    a = sb.shape_spectrum(sb.linearise(B, r, z, 20.0, pressure="none"), 2)["eigenvalues"]
    b = sb.shape_spectrum(sb.linearise(B, r, z, 20.0, pressure="none", zref=1.0),
                          2)["eigenvalues"]
    assert abs(a[0] - b[0]) > 1e-2


def test_fit_gauge_is_the_least_squares_shift(prolate):
    # the weights sum to 1, and the shift they give minimises || P S_g (p + c) dN ||_F,
    # the follower term of the normal traction in W: any other c makes it larger
    from tether.evolve.mechanics import normal_derivative
    B, r, z, bond = prolate
    fr = Frame(B, r, z, bond, 0.0, pressure="fit")
    assert abs(np.sum(fr.gauge_weights) - 1.0) < 1e-12
    dnr, dnz = normal_derivative(B, r, z)
    p = fr.normal_traction()

    def norm(c):
        M = fr.S_plain @ np.vstack([(p + c)[:, None] * dnr, (p + c)[:, None] * dnz])
        return np.linalg.norm(M - fr.SgT @ np.linalg.solve(fr.A, fr.Div @ M))

    scale = np.max(np.abs(p))
    best = norm(0.0)
    for dc in (1e-3, -1e-3, 1e-1, -1e-1):
        assert norm(dc * scale) > best
    # and reused weights (a nearby shape's) still define an exact gauge
    other = Frame(B, r, z, bond, 0.9, pressure="fit", shift=50.0,
                  gauge_weights=fr.gauge_weights)
    assert abs(other.gauge_weights @ other.normal_traction()) < 1e-10 * scale


def test_cli_names_the_gauges_of_the_frame():
    from tether.cli import evolve, stability
    assert set(evolve.PRESSURE_GAUGE_NAMES) == set(PRESSURE_GAUGES)
    assert set(stability.PRESSURE_GAUGE_NAMES) == set(PRESSURE_GAUGES)
    assert evolve.DEFAULT_PRESSURE_GAUGE in PRESSURE_GAUGES
    from tether.evolve.settings import EvolveSettings
    assert EvolveSettings().pressure_gauge == evolve.DEFAULT_PRESSURE_GAUGE
