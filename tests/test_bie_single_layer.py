"""Single-layer potential against exact Stokes solutions."""
import numpy as np
import pytest

from tether.bie.exact import ellipsoid_traction, hadamard_velocity, sphere_flow, spheroid_drag
from tether.surface.shapes import sphere, spheroid
from tether.bie.single_layer import far_factor, single_layer_matrix, single_layer_velocity

from helpers import observed_order


def _stack(fr, fz):
    return np.concatenate([np.ravel(fr), np.ravel(fz)])


def test_uniform_traction_on_sphere_gives_rigid_translation():
    # t = -(3/2) e_z on the unit sphere produces u = e_z on its surface
    for panels in (2, 5):
        mer = sphere(1.0, panels)
        N = mer.n_nodes
        u = single_layer_matrix(mer) @ _stack(np.zeros(N), -1.5 * np.ones(N))
        assert np.max(np.abs(u[:N])) < 1e-14
        assert np.max(np.abs(u[N:] - 1.0)) < 1e-14


def test_flow_off_the_sphere_inside_outside_and_close():
    mer = sphere(1.0, 4)
    N = mer.n_nodes
    dens = _stack(np.zeros(N), -1.5 * np.ones(N))
    th = np.linspace(0.0, np.pi, 7)
    pts = [[0, 0], [0, 2.0], [0.5, 0.3], [3.0, 4.0], [0.0, 1.0 + 1e-7], [0.0, -1.0 - 1e-3]]
    for d in (1e-2, 1e-4, 1e-7):  # just outside and just inside the surface
        for t in th:
            pts += [[(1 + d) * np.sin(t), (1 + d) * np.cos(t)],
                    [(1 - d) * np.sin(t), (1 - d) * np.cos(t)]]
    pts = np.abs(np.array(pts))
    u = single_layer_velocity(mer, dens, pts)
    assert np.max(np.abs(u - sphere_flow(pts))) < 2e-14


def test_points_on_the_surface_between_nodes():
    mer = sphere(1.0, 4)
    N = mer.n_nodes
    dens = _stack(np.zeros(N), -1.5 * np.ones(N))
    t = np.array([0.1234, 1.0, 2.5])
    pts = np.column_stack([np.sin(t), -np.cos(t)])
    u = single_layer_velocity(mer, dens, pts)
    assert np.max(np.abs(u - [0.0, 1.0])) < 1e-13


def test_hadamard_rybczynski_surface_velocity():
    # spherical drop, equal viscosities, traction jump Bo z n (+ a uniform tension, whose
    # 2 gamma0 n part lies in the null space): settles at -(4/15) Bo with internal flow
    bond, gamma0 = 3.0, 0.7
    mer = sphere(1.0, 6)
    nr, nz = mer.normal
    jump = bond * mer.z + 2 * gamma0
    u = single_layer_matrix(mer) @ _stack(jump * nr, jump * nz)
    N = mer.n_nodes
    U = hadamard_velocity(bond)
    theta = np.arctan2(mer.r, mer.z).ravel()
    tr, tz = mer.tangent
    un = u[:N] * nr.ravel() + u[N:] * nz.ravel()
    ut = u[:N] * tr.ravel() + u[N:] * tz.ravel()
    assert np.max(np.abs(un - U * np.cos(theta))) < 1e-14 * bond
    assert np.max(np.abs(ut - 0.75 * U * np.sin(theta))) < 1e-14 * bond


@pytest.mark.parametrize("ar", [1.0, 10.0, 200.0])
def test_exact_spheroid_traction_gives_unit_velocity(ar):
    mer = spheroid(1.0, 1.0 / ar)
    tr, tz = ellipsoid_traction(mer, spheroid_drag(1.0, 1.0 / ar))
    u = single_layer_matrix(mer) @ _stack(tr, tz)
    N = mer.n_nodes
    tol = 1e-13 if ar <= 10 else 3e-12  # at AR 200 the tip radius is 2.5e-5 of |z|
    assert np.max(np.abs(u[:N])) < tol and np.max(np.abs(u[N:] - 1.0)) < tol


def test_forward_error_converges_at_panel_order():
    # low-order panels (n = 4) on a spheroid of aspect ratio 3, h-refinement
    errs, hs = [], []
    for k in (4, 8, 16, 32):
        mer = spheroid(1.0, 1 / 3.0, n_uniform=k, n=4, grade=False)
        tr, tz = ellipsoid_traction(mer, spheroid_drag(1.0, 1 / 3.0))
        u = single_layer_matrix(mer) @ _stack(tr, tz)
        N = mer.n_nodes
        errs.append(max(np.max(np.abs(u[:N])), np.max(np.abs(u[N:] - 1))))
        hs.append(1.0 / k)
    assert observed_order(hs, errs) > 3.5, errs


def test_far_factor_is_consistent_with_panel_order():
    assert far_factor(16) == 1.0 and far_factor(8) > 2.0 and far_factor(4) > 15.0


def test_bad_points_are_rejected():
    mer = sphere()
    dens = np.zeros(2 * mer.n_nodes)
    with pytest.raises(ValueError, match="r >= 0"):
        single_layer_velocity(mer, dens, [[-0.1, 0.0]])
    with pytest.raises(ValueError, match="NaN"):
        single_layer_velocity(mer, dens, [[np.nan, 0.0]])
    with pytest.raises(ValueError, match="density"):
        single_layer_velocity(mer, dens[:-1], [[0.1, 0.0]])
