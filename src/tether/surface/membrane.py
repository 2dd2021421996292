r"""Membrane mechanics on a panelled meridian: curvatures, bending force, energy.

From node values r, z on Gauss-Legendre panels (a :class:`~tether.surface.meridian.Meridian`),
by spectral differentiation on each panel (docs/theory.md):

    psi = atan2(z_s, r_s),  c_m = psi_s = (r_u z_uu - z_u r_uu) / |x_u|^3,
    c_phi = sin(psi) / r (never evaluated at the poles: nodes are interior),
    H = -(c_m + c_phi)/2 (H = -1/R on a sphere),  K = c_m c_phi,
    Lap_s H = (1/r) d/ds (r dH/ds),
    f_m = {2 gamma H - [2 Lap_s H + 4 H (H^2 - K)]} n + (d gamma/ds) tau,
    E_b = (kappa/2) Int (2H)^2 dA = 2 Int H^2 dA   (8 pi for a sphere),
    A = 2 pi Int r ds,  V = pi Int r^2 z_s ds.

Units: curvatures 1/R0, f_m in kappa/R0^3, E_b in kappa.  The k-th derivative of a degree
n-1 panel interpolant converges as h^(n-k): the bending force (4th derivative of the
shape) needs high-order panels.  These routines are independent of the stationary solver's
own unknowns (which carry H and r dH/ds), which is why they make an independent check.
"""
from dataclasses import dataclass

import numpy as np

from ..bie.quadrature import differentiation_matrix, gauss_legendre


@dataclass
class Curvatures:
    psi: np.ndarray
    c_m: np.ndarray
    c_phi: np.ndarray
    H: np.ndarray
    K: np.ndarray
    dH_ds: np.ndarray
    lap_H: np.ndarray


def _d_du(values):
    d = differentiation_matrix(values.shape[1])
    return values @ d.T


def curvatures(mer):
    """Curvatures and Lap_s H at the nodes of ``mer`` (arrays (panels, n))."""
    ru, zu = mer.dr, mer.dz
    ruu, zuu = _d_du(ru), _d_du(zu)
    speed = np.hypot(ru, zu)
    psi = np.unwrap(np.arctan2(zu, ru).ravel()).reshape(ru.shape)
    c_m = (ru * zuu - zu * ruu) / speed ** 3
    c_phi = np.sin(psi) / mer.r
    H = -0.5 * (c_m + c_phi)
    K = c_m * c_phi
    dH = _d_du(H) / speed
    lap = _d_du(mer.r * dH) / (speed * mer.r)
    return Curvatures(psi=psi, c_m=c_m, c_phi=c_phi, H=H, K=K, dH_ds=dH, lap_H=lap)


def membrane_force(mer, gamma, curv=None):
    """(f_n, f_tau): normal and tangential membrane force density for tension ``gamma``."""
    c = curvatures(mer) if curv is None else curv
    gamma = np.broadcast_to(np.asarray(gamma, dtype=float), mer.r.shape)
    f_n = 2.0 * gamma * c.H - (2.0 * c.lap_H + 4.0 * c.H * (c.H ** 2 - c.K))
    f_tau = _d_du(np.array(gamma)) / mer.speed
    return f_n, f_tau


def traction_jump(mer, gamma, bond, curv=None):
    """Df = -f_m + Bo z n in (r, z) components at the nodes (stacked [Df_r; Df_z])."""
    f_n, f_tau = membrane_force(mer, gamma, curv)
    nr, nz = mer.normal
    tr, tz = mer.tangent
    jn = -f_n + bond * mer.z
    jt = -f_tau
    return np.concatenate([(jn * nr + jt * tr).ravel(), (jn * nz + jt * tz).ravel()])


def bending_energy(mer, curv=None):
    c = curvatures(mer) if curv is None else curv
    return float(2.0 * np.sum(c.H ** 2 * 2.0 * np.pi * mer.r * mer.ds))


def surface_integral(mer, values):
    """Int values dA over the surface of revolution."""
    return float(np.sum(np.asarray(values) * 2.0 * np.pi * mer.r * mer.ds))


def reduced_volume(area, volume):
    """v = V / (4 pi R_A^3 / 3), R_A = sqrt(A / 4 pi)."""
    return volume / (4.0 * np.pi / 3.0 * (area / (4.0 * np.pi)) ** 1.5)


def gl_weights(n):
    return gauss_legendre(n)[1]
