"""Membrane mechanics on panelled meridians: curvatures, Lap_s H, f_m, energy, A, V.

References: the sphere (closed form), the prolate spheroid (closed-form curvatures; H, dH/ds
and Lap_s H from a symbolic derivation evaluated in 30-digit arithmetic, independent of the
panel code), a capsule (cylinder with hemispherical caps) and slender spheroids for the
tether balance gamma = 1/(2 a^2).  Orders under h-refinement are fitted with
helpers.observed_order.
"""
from functools import lru_cache

import mpmath
import numpy as np
import pytest
import sympy as sp

from tether.surface import membrane
from tether.surface.meridian import Meridian
from tether.bie.quadrature import gauss_legendre
from tether.surface.shapes import graded_breaks, sphere, spheroid

from helpers import observed_order


# ------------------------------------------------------------------ references
def _spheroid_curve(a, b):
    """r = b sin t, z = -a cos t: semi-axis a along z, bottom pole first."""
    def curve(t):
        return b * np.sin(t), -a * np.cos(t), b * np.cos(t), a * np.sin(t)
    return curve


@lru_cache(maxsize=None)
def _exact_spheroid(a, b):
    """mpmath callables of theta: psi, c_m, c_phi, H, dH/ds, Lap_s H (symbolic derivation)."""
    th = sp.symbols("theta")
    A, B = sp.nsimplify(a), sp.nsimplify(b)
    r, z = B * sp.sin(th), -A * sp.cos(th)
    speed = sp.sqrt(sp.diff(r, th) ** 2 + sp.diff(z, th) ** 2)
    psi = sp.atan2(sp.diff(z, th), sp.diff(r, th))
    c_m = sp.diff(psi, th) / speed
    c_phi = sp.sin(psi) / r
    H = -(c_m + c_phi) / 2
    dH = sp.diff(H, th) / speed
    lap = sp.diff(r * dH, th) / (r * speed)
    return {k: sp.lambdify(th, e, "mpmath") for k, e in
            dict(psi=psi, c_m=c_m, c_phi=c_phi, H=H, dH_ds=dH, lap_H=lap).items()}


def _eval(f, t):
    with mpmath.workdps(30):
        return np.array([float(f(mpmath.mpf(float(x)))) for x in np.ravel(t)]).reshape(
            np.shape(t))


def _node_parameters(breaks, n):
    x, _ = gauss_legendre(n)
    br = np.asarray(breaks)
    return 0.5 * (br[:-1, None] + br[1:, None]) + 0.5 * np.diff(br)[:, None] * x[None, :]


def _rel_max_err(num, exact):
    return float(np.max(np.abs(num - exact)) / np.max(np.abs(exact)))


def capsule(a, ell, n=16, cap_panels=3, cyl_panels=6):
    """Cylinder of radius a and length ell with hemispherical caps; panel breaks at the
    junctions, so every panel lies on a cap or on the cylinder.  Returns (meridian, mask of
    the cylinder panels)."""
    t1 = 0.5 * np.pi
    t2 = t1 + ell / a
    t3 = t2 + 0.5 * np.pi

    def curve(t):
        t = np.asarray(t, dtype=float)
        front, cyl = t <= t1, (t > t1) & (t < t2)
        tt = np.where(front, t, t - ell / a)
        r = np.where(cyl, a, a * np.sin(tt))
        z = np.where(front, -0.5 * ell - a * np.cos(tt),
                     np.where(cyl, -0.5 * ell + a * (t - t1), 0.5 * ell - a * np.cos(tt)))
        return r, z, np.where(cyl, 0.0, a * np.cos(tt)), np.where(cyl, a, a * np.sin(tt))

    br = np.unique(np.concatenate([np.linspace(0, t1, cap_panels + 1),
                                   np.linspace(t1, t2, cyl_panels + 1),
                                   np.linspace(t2, t3, cap_panels + 1)]))
    mid = 0.5 * (br[:-1] + br[1:])
    return Meridian.from_parametrization(curve, br, n=n), (mid > t1) & (mid < t2)


# ------------------------------------------------------------------ sphere
@pytest.mark.parametrize("R", [1.0, 0.02, 3.0])
def test_sphere_curvatures_energy_and_force(R):
    # measured (n = 16, 4 panels): c_m, H, K to ~1e-13, Lap_s H R^3 ~ 1e-9, E_b to 4e-16
    mer = sphere(R, 4, n=16)
    c = membrane.curvatures(mer)
    assert np.max(np.abs(c.c_m * R - 1)) < 1e-12
    assert np.max(np.abs(c.c_phi * R - 1)) < 1e-14
    assert np.max(np.abs(c.H * R + 1)) < 1e-12           # H = -1/R
    assert np.max(np.abs(c.K * R * R - 1)) < 1e-12
    assert np.max(np.abs(c.dH_ds)) * R ** 2 < 1e-10
    assert np.max(np.abs(c.lap_H)) * R ** 3 < 1e-8       # Lap_s H = 0 (4th derivative)
    assert abs(membrane.bending_energy(mer) / (8 * np.pi) - 1) < 1e-13   # scale invariant
    assert abs(membrane.surface_integral(mer, 1.0) / (4 * np.pi * R * R) - 1) < 1e-13
    assert abs(mer.volume() / (4 * np.pi * R ** 3 / 3) - 1) < 1e-13
    assert abs(membrane.reduced_volume(mer.area(), mer.volume()) - 1) < 1e-13
    # uniform tension: f_m = 2 gamma H n (H^2 = K, Lap_s H = 0), no tangential part
    gamma = 5.0 / R ** 2
    f_n, f_tau = membrane.membrane_force(mer, gamma)
    assert np.max(np.abs(f_n - 2 * gamma * c.H)) * R ** 3 < 1e-8
    assert np.max(np.abs(f_n * R ** 3 + 10.0)) < 1e-8
    assert np.max(np.abs(f_tau)) * R ** 3 < 1e-12
    # tension linear in z: f_tau = d gamma/ds = (dgamma/dz) z_s
    f_n, f_tau = membrane.membrane_force(mer, (3.0 + 2.0 * mer.z / R) / R ** 2)
    assert np.max(np.abs(f_tau * R ** 3 - 2.0 * mer.tangent[1])) < 1e-12


def test_traction_jump_components_on_sphere():
    # Df = -f_m + Bo z n; uniform gamma on the unit sphere: Df = (2 gamma + Bo z) n
    mer = sphere(1.0, 4)
    gamma, bo = 1.7, 30.0
    Df = membrane.traction_jump(mer, gamma, bo)
    nr, nz = mer.normal
    jn = 2 * gamma + bo * mer.z
    N = mer.n_nodes
    assert np.max(np.abs(Df[:N] - (jn * nr).ravel())) < 1e-8
    assert np.max(np.abs(Df[N:] - (jn * nz).ravel())) < 1e-8
    # outward normal on the sphere: n = x
    assert np.max(np.abs(nr - mer.r)) < 1e-14 and np.max(np.abs(nz - mer.z)) < 1e-14


# ------------------------------------------------------------------ spheroid
def test_prolate_spheroid_against_symbolic_reference():
    # aspect ratio 4 on the graded 16-node mesh; reference from the symbolic derivation.
    # measured (12 panels): c_m 3e-13, c_phi 6e-14, H 1.2e-13, dH/ds 1.2e-10, Lap_s H 4.2e-9,
    # f_n 4.2e-9, f_tau 2.4e-12 (relative to their maxima)
    a, b = 2.0, 0.5
    # the mesh of shapes.spheroid (graded toward the poles), built here to know the nodes' t
    br = graded_breaks(8, (0.0, np.pi), 0.5 * b / a)
    mer = Meridian.from_parametrization(_spheroid_curve(a, b), br, n=16)
    ref = spheroid(a, b, n_uniform=8, n=16)
    assert np.array_equal(mer.r, ref.r) and np.array_equal(mer.z, ref.z)
    t = _node_parameters(br, 16)
    ex = _exact_spheroid(a, b)
    c = membrane.curvatures(mer)
    tol = dict(psi=1e-14, c_m=1e-12, c_phi=1e-12, H=1e-12, dH_ds=1e-9, lap_H=1e-7)
    for name, bound in tol.items():
        err = _rel_max_err(getattr(c, name), _eval(ex[name], t))
        assert err < bound, (name, err)
    # closed forms of the two principal curvatures
    q = a * a * np.sin(t) ** 2 + b * b * np.cos(t) ** 2
    assert _rel_max_err(c.c_m, a * b / q ** 1.5) < 1e-12
    assert _rel_max_err(c.c_phi, a / (b * np.sqrt(q))) < 1e-12
    # f_m normal component for a non-uniform tension against the reference
    gamma = 2.0 + np.cos(t)
    f_n, f_tau = membrane.membrane_force(mer, gamma)
    Hx, lapx = _eval(ex["H"], t), _eval(ex["lap_H"], t)
    Kx = a * b / q ** 1.5 * a / (b * np.sqrt(q))
    f_exact = 2 * gamma * Hx - (2 * lapx + 4 * Hx * (Hx * Hx - Kx))
    assert _rel_max_err(f_n, f_exact) < 1e-7
    speed = np.sqrt(q)                         # |x_theta|
    assert _rel_max_err(f_tau, -np.sin(t) / speed) < 1e-10


def test_spheroid_bending_energy_area_volume():
    a, b = 2.0, 0.5
    mer = spheroid(a, b, n_uniform=8, n=16)
    ex = _exact_spheroid(a, b)
    with mpmath.workdps(30):
        H = ex["H"]
        eb = mpmath.quad(lambda t: 2 * H(t) ** 2 * 2 * mpmath.pi * b * mpmath.sin(t)
                         * mpmath.sqrt(a * a * mpmath.sin(t) ** 2 + b * b * mpmath.cos(t) ** 2),
                         [0, mpmath.pi / 2, mpmath.pi])
    assert abs(membrane.bending_energy(mer) / float(eb) - 1) < 1e-12
    assert membrane.bending_energy(mer) > 8 * np.pi          # the sphere is the minimum
    e = np.sqrt(1 - b * b / (a * a))
    area = 2 * np.pi * b * b * (1 + a / (b * e) * np.arcsin(e))
    assert abs(membrane.surface_integral(mer, 1.0) / area - 1) < 1e-13
    assert abs(mer.volume() / (4 * np.pi * a * b * b / 3) - 1) < 1e-13


@pytest.mark.parametrize("n, panels", [(6, (8, 16, 32, 64)), (8, (4, 8, 16))])
def test_derivative_orders_from_node_positions(n, panels):
    # Only r, z at the nodes (Meridian.from_nodes): psi, c_m, dH/ds, Lap_s H are the 1st to
    # 4th derivatives of the shape and converge as h^(n-k).  Measured orders (spheroid
    # 1.5 x 1): n = 6: 5.0, 4.0, 3.05, 2.7; n = 8: 6.9, 5.9, 6.5, 5.3 (meshes chosen
    # above the rounding floor, which for Lap_s H grows like eps h^-4).
    a, b = 1.5, 1.0
    ex = _exact_spheroid(a, b)
    errs = {k: [] for k in ("psi", "c_m", "dH_ds", "lap_H")}
    hs = []
    for P in panels:
        br = np.linspace(0, np.pi, P + 1)
        m0 = Meridian.from_parametrization(_spheroid_curve(a, b), br, n=n)
        mer = Meridian.from_nodes(m0.r, m0.z)
        t = _node_parameters(br, n)
        c = membrane.curvatures(mer)
        for k in errs:
            errs[k].append(_rel_max_err(getattr(c, k), _eval(ex[k], t)))
        hs.append(np.pi / P)
    for k, order in zip(errs, (1, 2, 3, 4)):
        p = observed_order(hs, errs[k])
        assert n - order - 0.5 < p < n - order + 2, (k, p, errs[k])
    # the finest Lap_s H: 3.4e-5 (n = 6, 64 panels), 1.1e-5 (n = 8, 16 panels) relative
    assert errs["lap_H"][-1] < 1e-4


def test_derivative_orders_with_exact_tangents():
    # With r_u, z_u supplied (from_parametrization; the stationary solver supplies them from
    # psi), one numerical derivative less is taken: c_m ~ h^n, Lap_s H ~ h^(n-3) at least.
    # measured at n = 6 (spheroid 1.5 x 1, 4..32 panels): c_m 6.0, dH/ds 4.5, Lap_s H 3.6
    a, b, n = 1.5, 1.0, 6
    ex = _exact_spheroid(a, b)
    errs = {k: [] for k in ("c_m", "dH_ds", "lap_H")}
    hs = []
    for P in (4, 8, 16, 32):
        br = np.linspace(0, np.pi, P + 1)
        mer = Meridian.from_parametrization(_spheroid_curve(a, b), br, n=n)
        c = membrane.curvatures(mer)
        t = _node_parameters(br, n)
        for k in errs:
            errs[k].append(_rel_max_err(getattr(c, k), _eval(ex[k], t)))
        hs.append(np.pi / P)
    for k, order in zip(errs, (1, 2, 3)):
        p = observed_order(hs, errs[k])
        assert p > n - order - 0.5, (k, p, errs[k])


def test_pole_limit_c_phi_tends_to_c_m():
    # c_phi = sin(psi)/r is evaluated at the node nearest the pole only (nodes are interior).
    # Shrinking the pole panel of a 2 x 0.5 spheroid: c_phi stays exact to rounding (no 0/0
    # loss), and c_phi - c_m -> 0 like theta0^2 (both even in theta, equal at the pole).
    a, b, n = 2.0, 0.5, 16
    x, _ = gauss_legendre(n)
    diffs, th0 = [], []
    for h in (1e-1, 1e-2, 1e-3, 1e-4):
        br = np.concatenate([[0.0, h], np.linspace(0, np.pi, 9)[1:]])
        mer = Meridian.from_parametrization(_spheroid_curve(a, b), br, n=n)
        c = membrane.curvatures(mer)
        t0 = 0.5 * h * (1 + x[0])
        q = a * a * np.sin(t0) ** 2 + b * b * np.cos(t0) ** 2
        assert abs(c.c_phi[0, 0] * b * np.sqrt(q) / a - 1) < 1e-14
        assert abs(c.c_m[0, 0] * q ** 1.5 / (a * b) - 1) < 1e-12
        # the pole value c_m = c_phi = a / b^2; c_phi = (a/b^2)(1 - (a^2-b^2) t^2/(2b^2) + ..)
        assert abs(c.c_phi[0, 0] / (a / b ** 2) - 1) < 1.01 * (a * a - b * b) / (
            2 * b * b) * t0 ** 2 + 1e-13
        diffs.append(abs(c.c_phi[0, 0] - c.c_m[0, 0]))
        th0.append(t0)
        # Lap_s H next to the pole (divided by r ~ t0): two more spectral derivatives on a
        # panel of size h lose digits like eps h^-2.  measured relative errors 6.6e-11,
        # 3.2e-8, 6.1e-7, 7.6e-5 for h = 1e-1 ... 1e-4: a known floor (docs/measurements.md)
        lap_exact = _eval(_exact_spheroid(a, b)["lap_H"], np.array([t0]))[0]
        assert abs(c.lap_H[0, 0] / lap_exact - 1) < 1e-11 / h ** 2
    p = observed_order(th0, diffs)
    assert 1.9 < p < 2.1, (p, diffs)


# ------------------------------------------------------------------ tether balance
@pytest.mark.parametrize("a", [1.0, 0.1, 0.02])
def test_cylinder_tether_balance(a):
    # On a cylinder of radius a: c_m = 0, c_phi = 1/a, H = -1/(2a), K = 0, Lap_s H = 0, so
    # f_n = -gamma/a + 1/(2 a^3) vanishes for gamma = 1/(2 a^2).  Measured: |f_n| 2 a^3 ~ 2e-13.
    mer, cyl = capsule(a, 20 * a)
    c = membrane.curvatures(mer)
    assert np.max(np.abs(c.c_m[cyl])) * a < 1e-12
    assert np.max(np.abs(c.H[cyl] * 2 * a + 1)) < 1e-12
    assert np.max(np.abs(c.K[cyl])) * a * a < 1e-12
    assert np.max(np.abs(c.lap_H[cyl])) * a ** 3 < 1e-11
    assert np.max(np.abs(c.H[~cyl] * a + 1)) < 1e-11          # hemispherical caps
    star = 1.0 / (2 * a * a)
    f_n, _ = membrane.membrane_force(mer, star)
    assert np.max(np.abs(f_n[cyl])) * 2 * a ** 3 < 1e-11
    # away from the balance: f_n = -(gamma - gamma*)/a (inward when over-tense)
    f_n, _ = membrane.membrane_force(mer, 3 * star)
    assert np.max(np.abs(f_n[cyl] * a / (2 * star) + 1)) < 1e-11
    area = 4 * np.pi * a * a + 2 * np.pi * a * 20 * a
    assert abs(mer.area() / area - 1) < 1e-13
    assert abs(mer.volume() / (4 * np.pi * a ** 3 / 3 + 20 * np.pi * a ** 3) - 1) < 1e-13


def test_slender_spheroid_approaches_tether_balance():
    # At the equator of a spheroid with semi-axes 1 x b the body is locally a cylinder of
    # radius b up to corrections in b^2: with gamma = 1/(2 b^2), 2 b^3 f_n -> 0.  The O(b^2)
    # terms of 2 gamma H + 4 H (H^2 - K) and of 2 Lap_s H cancel at the equator, leaving
    # 2 b^3 f_n ~ 3 b^4.  The equator is a node (odd n, panel centred at theta = pi/2).  The
    # discrete f_n is checked against the symbolic one, then its decay (measured order 3.97).
    vals, bs = [], []
    for ar in (5, 10, 20, 40):
        b = 1.0 / ar
        mer = spheroid(1.0, b, n_uniform=9, n=15)
        i = np.unravel_index(np.argmin(np.abs(mer.z)), mer.z.shape)
        assert abs(mer.z[i]) < 1e-15
        f_n, _ = membrane.membrane_force(mer, 1.0 / (2 * b * b))
        ex = _exact_spheroid(1.0, b)
        H, lap = (_eval(ex[k], np.array([0.5 * np.pi]))[0] for k in ("H", "lap_H"))
        K = b * (1 / b)                               # c_m c_phi at the equator
        f_exact = 2 * H / (2 * b * b) - (2 * lap + 4 * H * (H * H - K))
        assert abs(f_n[i] - f_exact) * 2 * b ** 3 < 1e-9, (ar, f_n[i], f_exact)
        vals.append(abs(f_n[i]) * 2 * b ** 3)
        bs.append(b)
    p = observed_order(bs, vals)
    assert 3.8 < p < 4.2, (p, vals)
    assert vals[-1] < 4 * bs[-1] ** 4
