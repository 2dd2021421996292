"""The Stokes ring kernel against an independent high-precision evaluation.

References: (i) the closed forms in K and E evaluated with mpmath at 40 digits (catches
rounding losses of our float evaluation); (ii) direct numerical integration of the free
space Stokeslet over the azimuth (catches derivation errors in the closed forms).
"""
import mpmath as mp
import numpy as np
import pytest

from tether.bie.ring_kernel import M_SERIES, ring_kernel, ring_kernel_split


def closed_mp(r0, z0, r, z):
    r0, z0, r, z = map(mp.mpf, (r0, z0, r, z))
    dz = z0 - z
    rho2 = (r + r0) ** 2 + dz ** 2
    d2 = (r - r0) ** 2 + dz ** 2
    rho = mp.sqrt(rho2)
    m = 4 * r * r0 / rho2
    K, E = mp.ellipk(m), mp.ellipe(m)
    zz = 4 * r / rho * (K + dz ** 2 * E / d2)
    zr = -2 * dz / rho * (K + (r ** 2 - r0 ** 2 - dz ** 2) * E / d2)
    if r0 == 0:
        # on the axis: point Stokeslet of the ring, m = 0
        rz = mp.mpf(0)
        rr = mp.mpf(0)
    else:
        rz = 2 * dz * r / (r0 * rho) * (K - (dz ** 2 + r ** 2 - r0 ** 2) * E / d2)
        rr = 2 / (r0 * rho) * ((2 * dz ** 2 + r ** 2 + r0 ** 2) * K - (
            2 * dz ** 4 + 3 * dz ** 2 * (r ** 2 + r0 ** 2) + (r ** 2 - r0 ** 2) ** 2) * E / d2)
    return np.array([float(v) for v in (zz, zr, rz, rr)])


def azimuthal_mp(r0, z0, r, z):
    """r * Int_0^{2pi} G dphi by adaptive quadrature (components zz, zr, rz, rr)."""
    r0, z0, r, z = map(mp.mpf, (r0, z0, r, z))
    pts = [0] + [mp.mpf(10) ** (-k) for k in range(8, 0, -1)] + [mp.pi / 2, mp.pi]

    def g(phi, c):
        dx = r0 - r * mp.cos(phi)
        dy = -r * mp.sin(phi)
        dz = z0 - z
        d2 = dx * dx + dy * dy + dz * dz
        d = mp.sqrt(d2)
        d3 = d * d2
        ddf = dx * mp.cos(phi) + dy * mp.sin(phi)
        return (1 / d + dz * dz / d3, dz * ddf / d3, dx * dz / d3,
                mp.cos(phi) / d + dx * ddf / d3)[c]

    return np.array([float(2 * r * mp.quad(lambda p: g(p, c), pts)) for c in range(4)])


def normwise(a, b):
    return np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b))


def test_random_sweep_against_mpmath_closed_form():
    mp.mp.dps = 40
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(600):
        r0 = 10 ** rng.uniform(-6, 0.5)
        if rng.random() < 0.5:
            r = 10 ** rng.uniform(-6, 0.5)
        else:  # close to the target ring: m -> 1
            r = r0 * (1 + rng.choice([-1, 1]) * 10 ** rng.uniform(-9, -1))
        dz = rng.choice([-1, 1]) * 10 ** rng.uniform(-9, 0.5)
        worst = max(worst, normwise(ring_kernel(r0, dz, r, 0.0), closed_mp(r0, dz, r, 0.0)))
    assert worst < 2e-14


def test_near_singular_components_individually():
    # each component to full relative precision as the source approaches the target ring
    mp.mp.dps = 60
    for d in (1e-3, 1e-5, 1e-8, 1e-11):
        for args in ((1.0, d, 1.0, 0.0), (1.0, d, 1.0 + d, 0.0), (0.02, d, 0.02, 0.0)):
            ours = np.array(ring_kernel(*args))
            ref = closed_mp(*args)
            assert np.all(np.abs(ours - ref) <= 1e-14 * np.abs(ref) + 1e-300), (args, ours, ref)


@pytest.mark.parametrize("args", [
    (1.0, 0.0, 1.0, 0.3), (0.3, 0.1, 0.31, 0.1), (1e-6, 0.0, 0.5, 0.2), (0.0, 0.0, 0.5, 0.2),
    (2.0, 0.0, 0.01, 5.0), (0.02, 0.0, 0.02, 0.003), (0.5, 0.0, 1e-7, 0.3), (0.1, 0.0, 0.2, 0.05),
])
def test_against_direct_azimuthal_integration(args):
    mp.mp.dps = 30
    assert normwise(ring_kernel(*args), azimuthal_mp(*args)) < 1e-14


def test_continuity_at_series_switch_and_axis_limit():
    # just below and above the switch between series and closed form
    r0, r = 1.0, 1.0
    dz = np.sqrt(4 * r * r0 / M_SERIES - (r + r0) ** 2)
    below = np.array(ring_kernel(r0, dz * (1 + 1e-12), r, 0.0))
    above = np.array(ring_kernel(r0, dz * (1 - 1e-12), r, 0.0))
    assert normwise(below, above) < 1e-11
    # target approaching the axis: u_r rows vanish linearly, u_z rows tend to the axis value
    on_axis = np.array(ring_kernel(0.0, 0.3, 0.7, -0.2))
    assert on_axis[2] == 0.0 and on_axis[3] == 0.0
    near = np.array(ring_kernel(1e-9, 0.3, 0.7, -0.2))
    assert abs(near[0] - on_axis[0]) < 1e-8 * abs(on_axis[0])
    assert abs(near[1] - on_axis[1]) < 1e-8 * abs(on_axis[0])


def test_split_form_recombines():
    for args in ((1.0, 1e-3, 1.0, 0.0), (0.4, 0.05, 0.3, 0.0)):
        reg, lg, rho2, delta2 = ring_kernel_split(*args)
        full = reg - np.log(delta2 / rho2) * lg
        assert normwise(full, np.array(ring_kernel(*args))) < 1e-15
