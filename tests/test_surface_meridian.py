"""Panelled meridians: integrals of known shapes and rejection of bad curves."""
import numpy as np
import pytest

from tether.surface.meridian import Meridian, MeridianError
from tether.surface.shapes import sphere, spheroid

from helpers import observed_order


def prolate_area(a, b):
    e = np.sqrt(1 - b * b / (a * a))
    return 2 * np.pi * b * b * (1 + a / (b * e) * np.arcsin(e))


def test_sphere_and_spheroid_integrals():
    s = sphere(1.0, 4)
    assert abs(s.area() - 4 * np.pi) < 1e-13 and abs(s.volume() - 4 * np.pi / 3) < 1e-13
    for ar in (2.0, 10.0, 200.0):
        m = spheroid(1.0, 1 / ar)
        assert abs(m.area() - prolate_area(1.0, 1 / ar)) < 1e-12 * m.area()
        assert abs(m.volume() - 4 * np.pi / (3 * ar ** 2)) < 1e-12 * m.volume()


def test_area_convergence_order_matches_panel_degree():
    # n nodes per panel: Gauss-Legendre integrates the degree n-1 interpolant; h-refinement
    # at n = 4 converges at order 2n = 8 for the area of a smooth spheroid
    errs, hs = [], []
    for k in (4, 8, 16):
        m = spheroid(1.0, 0.5, n_uniform=k, n=4, grade=False)
        errs.append(abs(m.area() - prolate_area(1.0, 0.5)))
        hs.append(1.0 / k)
    assert observed_order(hs, errs) > 7.0


def _circle(t):
    return np.sin(t), -np.cos(t), np.cos(t), np.sin(t)


def test_rejects_bad_meridians():
    with pytest.raises(MeridianError, match="not closed"):
        Meridian.from_parametrization(_circle, np.linspace(0.0, 2.5, 5))
    with pytest.raises(MeridianError, match="r >= 0"):
        Meridian.from_parametrization(
            lambda t: (np.sin(2 * t), -np.cos(t), 2 * np.cos(2 * t), np.sin(t)),
            np.linspace(0, np.pi, 5))
    with pytest.raises(MeridianError, match="NaN"):
        m = sphere()
        r = m.r.copy()
        r[1, 3] = np.nan
        Meridian(r, m.z, m.dr, m.dz).validate()
    with pytest.raises(MeridianError, match="wrong way"):
        Meridian.from_parametrization(
            lambda t: (np.sin(t), np.cos(t), np.cos(t), -np.sin(t)), np.linspace(0, np.pi, 5))
    with pytest.raises(MeridianError, match="intersects itself"):
        # r = sin t, z = -cos t + sin 2t: the points t = pi/6 and 5 pi/6 coincide at (0.5, 0)
        Meridian.from_parametrization(
            lambda t: (np.sin(t), -np.cos(t) + np.sin(2 * t), np.cos(t),
                       np.sin(t) + 2 * np.cos(2 * t)), np.linspace(0, np.pi, 9))
    with pytest.raises(MeridianError, match="do not join"):
        m = sphere(1.0, 4)
        z = m.z.copy()
        z[2] += 0.1
        Meridian.from_nodes(m.r, z)
