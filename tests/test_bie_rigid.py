"""Resistance problem: rigid sphere and prolate spheroids up to aspect ratio 200."""
import numpy as np
import pytest

from tether.bie.exact import ellipsoid_traction, spheroid_drag
from tether.bie.rigid import rigid_traction
from tether.surface.shapes import sphere, spheroid

from helpers import observed_order


def test_rigid_sphere_uniform_traction_and_stokes_drag():
    res = rigid_traction(sphere(1.0, 4))
    assert abs(res.drag - 6 * np.pi) < 1e-13 * 6 * np.pi
    assert np.max(np.abs(res.traction_z + 1.5)) < 1e-11
    assert np.max(np.abs(res.traction_r)) < 1e-11
    assert abs(res.null_component) < 1e-14 and res.residual < 1e-13


@pytest.mark.parametrize("ar, tol", [(1.0, 1e-12), (2.0, 1e-12), (5.0, 1e-12),
                                     (10.0, 1e-10), (50.0, 1e-10), (100.0, 1e-9),
                                     (200.0, 1e-8)])
def test_prolate_spheroid_drag(ar, tol):
    # tolerances: the targets (1e-10 up to AR 10, 1e-8 at AR 200); the
    # measured errors are near 1e-15 (BENCHMARKS.md)
    res = rigid_traction(spheroid(1.0, 1.0 / ar))
    exact = spheroid_drag(1.0, 1.0 / ar)
    assert abs(res.drag - exact) < tol * exact


@pytest.mark.parametrize("ar, tol", [(3.0, 1e-10), (10.0, 1e-10), (200.0, 3e-8)])
def test_prolate_spheroid_traction_distribution(ar, tol):
    # pointwise, relative to the local exact traction (which varies by 1/AR along the body);
    # at AR 200 the floor is the tip geometry itself (radius 2.5e-5 next to |z| = 1)
    mer = spheroid(1.0, 1.0 / ar)
    res = rigid_traction(mer)
    _, tz = ellipsoid_traction(mer, spheroid_drag(1.0, 1.0 / ar))
    err = np.hypot(res.traction_r, res.traction_z - tz) / np.abs(tz)
    assert np.max(err) < tol


def test_fine_mesh_traction_stays_accurate():
    # 2,048 unknowns on a sphere: LU of a bordered system lost 4 digits here (growth 1e5);
    # the deflated, equilibrated, refined solve must not
    res = rigid_traction(sphere(1.0, 64))
    assert np.max(np.hypot(res.traction_r, res.traction_z + 1.5)) < 1.5e-10


def test_oblate_spheroid_drag():
    for ar in (0.5, 0.1):
        res = rigid_traction(spheroid(ar, 1.0))
        exact = spheroid_drag(ar, 1.0)
        assert abs(res.drag - exact) < 1e-12 * exact


def test_drag_converges_at_panel_order():
    errs, hs = [], []
    for k in (4, 8, 16, 32):
        res = rigid_traction(spheroid(1.0, 0.5, n_uniform=k, n=4, grade=False))
        errs.append(abs(res.drag - spheroid_drag(1.0, 0.5)) / spheroid_drag(1.0, 0.5))
        hs.append(1.0 / k)
    assert observed_order(hs, errs) > 4.0, errs
