"""The drainage law's pieces (tether.dynamics.drainage) against exact values: the pressure
of a uniform normal traction, the volume beyond a plane, the Poiseuille conductance of
tubes, and the uniform interior pressure of a stationary state."""
import pickle
import numpy as np
import pytest

from tether.dynamics import drainage
from tether.steady import shape_equation as se
from tether.surface.membrane import traction_jump
from tether.surface.shapes import sphere


def uniform_normal(mer, c):
    nr, nz = mer.normal
    return np.concatenate([(c * nr).ravel(), (c * nz).ravel()])


def test_a_uniform_normal_traction_is_a_pressure_jump():
    """Df = c n drives no flow; its single layer is the pressure c inside, 0 outside."""
    mer = sphere(1.0, n_panels=8, n=16)
    inside = drainage.axis_pressure(mer, uniform_normal(mer, 3.0), [-0.6, 0.0, 0.5])
    outside = drainage.axis_pressure(mer, uniform_normal(mer, 3.0), [-2.0, 1.7])
    assert np.allclose(inside, 3.0, rtol=0, atol=1e-10)
    assert np.allclose(outside, 0.0, rtol=0, atol=1e-10)


def test_volume_beyond_a_plane_and_its_first_order_change():
    """The cut is by nodes: exact when it takes the whole surface or crosses a thin tube;
    across a sphere within pi r(z_cut)^2 times the node spacing."""
    mer = sphere(1.0, n_panels=8, n=16)
    assert drainage.daughter_volume(mer, -2.0) == pytest.approx(4 * np.pi / 3, rel=1e-12)
    spacing = np.max(np.abs(np.diff(mer.z.ravel())))
    for z_cut in (0.0, 0.5):
        h = 1.0 - z_cut
        cap = np.pi * h * h * (3.0 - h) / 3.0
        bound = np.pi * (1.0 - z_cut ** 2) * spacing
        assert abs(drainage.daughter_volume(mer, z_cut) - cap) < bound
    # zeta = 1 everywhere: the whole sphere's area, d(4 pi R^3 / 3) / dR = 4 pi
    ones = np.ones(mer.r.shape)
    assert drainage.daughter_volume(mer, -2.0, ones) == pytest.approx(4 * np.pi, rel=1e-12)


def test_conductance_of_a_uniform_and_of_a_conical_tube():
    z = np.linspace(0.0, 2.0, 20001)
    G, G_uniform = drainage.conductance(z, np.full_like(z, 0.1), z, 0.0, 2.0)
    assert G == pytest.approx(np.pi * 0.1 ** 4 / 16.0, rel=1e-12)
    assert G_uniform == pytest.approx(G, rel=1e-12)
    # r = a + b z: Int dz / r^4 = (1 / (3 b)) (1 / a^3 - 1 / (a + 2 b)^3)
    a, b = 0.1, 0.05
    G, G_uniform = drainage.conductance(z, a + b * z, z, 0.0, 2.0)
    exact = np.pi / 8.0 / ((1.0 / (3 * b)) * (a ** -3 - (a + 2 * b) ** -3))
    assert G == pytest.approx(exact, rel=1e-6)
    assert G_uniform == pytest.approx(np.pi * a ** 4 / 16.0, rel=1e-12)


@pytest.fixture(scope="module")
def pear(pear_continuation):
    return pickle.loads(pear_continuation)[0]


def test_the_interior_pressure_of_a_stationary_state_is_uniform(pear):
    """At rest the interior fluid is still: the pressure on the axis is the same at every
    interior point, against a traction jump of ~Bo."""
    mer = pear.meridian()
    Df = traction_jump(mer, pear.nodes[..., se.GAMMA], pear.bond)
    z = mer.z.ravel()
    points = np.linspace(z.min(), z.max(), 9)[2:-2]
    p = drainage.axis_pressure(mer, Df, points)
    assert np.ptp(p) < 1e-6 * pear.bond, p


def test_a_shape_without_a_tether_is_refused(pear):
    with pytest.raises(ValueError, match="no tether"):
        drainage.mode_drainage(pear)


def test_the_table_gives_each_estimate_against_tau():
    row = dict(delta=0.97, bo=300.0, tether_radius=0.035, tether_length=2.4,
               relaxation_time=10.0, tau_poiseuille=8.0, tau_poiseuille_uniform=25.0,
               stationary_pressure_difference=1e-5)
    table = drainage.markdown([row])
    assert "| 300 | 0.0350 | 2.400 | 10 | 8 | 25 | 1.0e-05 | 0.800 |" in table
