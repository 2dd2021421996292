"""Reference formulas: limits and branch continuity."""
import mpmath as mp
import numpy as np
import pytest

from tether.bie.exact import sphere_flow, spheroid_drag


def test_spheroid_drag_against_high_precision():
    mp.mp.dps = 40
    for ar in (1.0001, 1.01, 1.3, 2.0, 200.0, 1e3):
        a, b = mp.mpf(1), 1 / mp.mpf(ar)
        e = mp.sqrt(1 - b ** 2 / a ** 2)
        ref = 16 * mp.pi * a * e ** 3 / ((1 + e ** 2) * mp.log((1 + e) / (1 - e)) - 2 * e)
        assert abs(spheroid_drag(1.0, 1.0 / ar) - float(ref)) < 1e-15 * float(ref)
    for ar in (0.999, 0.9, 0.5, 0.1):
        a, b = mp.mpf(ar), mp.mpf(1)
        e = mp.sqrt(1 - a ** 2 / b ** 2)
        ref = 8 * mp.pi * b * e ** 3 / (e * mp.sqrt(1 - e ** 2) - (1 - 2 * e ** 2) * mp.asin(e))
        assert abs(spheroid_drag(ar, 1.0) - float(ref)) < 1e-14 * float(ref)


def test_spheroid_drag_limits():
    assert spheroid_drag(2.0, 2.0) == pytest.approx(12 * np.pi, rel=1e-15)
    assert spheroid_drag(1e-9, 1.0) == pytest.approx(16.0, rel=1e-6)  # broadside disk
    with pytest.raises(ValueError):
        spheroid_drag(-1.0, 1.0)


def test_sphere_flow_matches_boundary_and_decays():
    th = np.linspace(0, np.pi, 9)
    on = sphere_flow(np.column_stack([np.sin(th), np.cos(th)]))
    assert np.allclose(on, [0, 1], atol=1e-15)
    far = sphere_flow([[0.0, 1e4]])
    assert abs(far[0, 1] - 1.5e-4) < 1e-7  # Stokeslet 3/(2R) along the axis
