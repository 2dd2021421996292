"""Exact Stokes solutions used as references (dimensionless, eta = 1).

* :func:`spheroid_drag`: axial translation of a prolate (Oberbeck 1876; Chwang & Wu 1975)
  or oblate spheroid, D = 16 pi a e^3 / [(1 + e^2) ln((1+e)/(1-e)) - 2 e] with
  e = sqrt(1 - b^2/a^2) for a > b (series near e = 0), and
  D = 8 pi b e^3 / [e sqrt(1-e^2) - (1 - 2 e^2) arcsin e], e = sqrt(1 - a^2/b^2) for a < b;
* :func:`ellipsoid_traction`: the traction on a translating ellipsoid is parallel to the
  force, t = F (x . n) / (3 V) (so it is -(3/2) e_z on the unit sphere);
* :func:`sphere_flow`: flow of the unit-velocity translating sphere of radius a
  (Stokeslet plus potential dipole outside, uniform inside);
* Hadamard-Rybczynski drop with equal viscosities: U = -(4/15) Bo and surface velocity
  u.n = U cos(theta), u.tau = (3/4) U sin(theta) (tau from the bottom to the top pole).
"""
from math import comb

import numpy as np


def spheroid_drag(axial, equatorial):
    """Drag coefficient of a spheroid translating along its symmetry axis."""
    a, b = float(axial), float(equatorial)
    if not (a > 0 and b > 0 and np.isfinite(a) and np.isfinite(b)):
        raise ValueError("spheroid semi-axes must be positive and finite")
    if a >= b:
        e2 = 1.0 - (b / a) ** 2
        e = np.sqrt(e2)
        if e < 0.3:
            # 8 pi a / sum_k 4k/(4k^2-1) e^{2(k-1)}: no cancellation as e -> 0
            s = sum(4.0 * k / (4.0 * k * k - 1.0) * e2 ** (k - 1) for k in range(1, 40))
            return 8.0 * np.pi * a / s
        # (1+e)/(1-e) = ((1+e) a/b)^2 exactly: avoids the rounding of 1 - e when a >> b
        den = (1.0 + e2) * 2.0 * np.log((1.0 + e) * a / b) - 2.0 * e
        return 16.0 * np.pi * a * e ** 3 / den
    e2 = 1.0 - (a / b) ** 2
    e = np.sqrt(e2)
    if e < 0.05:
        # same limit 6 pi b; expand e sqrt(1-e^2) - (1-2e^2) arcsin(e) = (4/3) e^3 + ...
        # series of e sqrt(1-e^2) - (1-2e^2) asin(e) in odd powers, computed numerically
        ks = np.arange(0, 25)
        asin_c = np.array([comb(2 * k, k) / (4.0 ** k * (2 * k + 1)) for k in ks])  # e^{2k+1}
        sq_c = np.array([(-1) ** k * _binom_half(k) for k in ks])                     # e^{2k+1}
        c = sq_c - asin_c.copy()
        c[1:] += 2.0 * asin_c[:-1]
        s = sum(c[k] * e2 ** (k - 1) for k in range(1, 25))
        return 8.0 * np.pi * b / s
    den = e * np.sqrt(1.0 - e2) - (1.0 - 2.0 * e2) * np.arcsin(e)
    return 8.0 * np.pi * b * e ** 3 / den


def _binom_half(k):
    """binomial(1/2, k)."""
    v = 1.0
    for i in range(k):
        v *= (0.5 - i) / (i + 1)
    return v


def ellipsoid_traction(mer, drag):
    """Exact traction (t_r, t_z) at the nodes of a spheroid meridian translating with e_z."""
    nr, nz = mer.normal
    support = mer.r * nr + mer.z * nz
    t_z = -drag * support / (3.0 * mer.volume())
    return np.zeros_like(t_z), t_z


def sphere_flow(points, radius=1.0):
    """Velocity (u_r, u_z) of the flow due to a sphere translating with unit velocity e_z."""
    pts = np.atleast_2d(points)
    r, z = pts[:, 0], pts[:, 1]
    R = np.hypot(r, z)
    a = radius
    out = np.zeros_like(pts, dtype=float)
    inside = R < a
    Ro = np.where(inside, 1.0, R)
    # u = (3a/4)(e_z/R + x z/R^3) + (a^3/4)(e_z/R^3 - 3 x z/R^5)
    cst = 0.75 * a / Ro + 0.25 * a ** 3 / Ro ** 3
    cxx = 0.75 * a / Ro ** 3 - 0.75 * a ** 3 / Ro ** 5
    out[:, 0] = cxx * r * z
    out[:, 1] = cst + cxx * z * z
    out[inside] = [0.0, 1.0]
    return out


def hadamard_velocity(bond):
    """Settling velocity of a spherical drop of equal viscosity (traction jump Bo z n)."""
    return -4.0 / 15.0 * bond
