r"""Free-space Stokeslet integrated over a ring: the axisymmetric single-layer kernel (numba).

A point force density f = f_r e_r + f_z e_z spread uniformly on the ring of radius ``r`` at
height ``z`` induces at the target (r0, z0) the velocity (docs/theory.md)

    u_a(r0, z0) = -(1/(8 pi)) * M_ab(r0, z0; r, z) f_b,
    M_ab = r * Int_0^{2 pi} G_ab dphi,     G_ij = delta_ij/|d| + d_i d_j/|d|^3,

so that the single-layer potential of an axisymmetric surface with meridian (r(s), z(s)) is
u_a(x0) = -(1/(8 pi)) Int M_ab(x0; x(s)) Df_b(s) ds.  Components are returned in the order
(zz, zr, rz, rr): first index the target velocity component, second the source force
component.  With dz = z0 - z, rho^2 = (r + r0)^2 + dz^2, delta^2 = (r - r0)^2 + dz^2,
m = 4 r r0 / rho^2 and m1 = 1 - m = delta^2 / rho^2 (Pozrikidis 1992, eqs. 2.4.10-2.4.11,
rederived in ``docs/ring_kernel.md``):

    M_zz = (4 r / rho) [K + dz^2 E / delta^2]
    M_zr = -(2 dz / rho) [K + (r^2 - r0^2 - dz^2) E / delta^2]
    M_rz = (2 dz r / (r0 rho)) [K - (dz^2 + r^2 - r0^2) E / delta^2]
    M_rr = (2 / (r0 rho)) [(2 dz^2 + r^2 + r0^2) K
                           - (2 dz^4 + 3 dz^2 (r^2 + r0^2) + (r^2 - r0^2)^2) E / delta^2]

These closed forms cancel catastrophically as m -> 0 (targets near the axis, r0 -> 0, and
far rings), so for m < ``M_SERIES`` the kernel is evaluated from the moments

    I_p^n = Int_0^{2pi} cos^n(phi) / |d|^p dphi = (4 / rho^p) Q_p^n(m),
    Q_p^n(m) = Int_0^{pi/2} (2 sin^2 t - 1)^n (1 - m sin^2 t)^{-p/2} dt,

whose Taylor series in m (exact rational coefficients) converge like m^k:

    M_zz = r [I_1^0 + dz^2 I_3^0],           M_zr = r dz [r0 I_3^1 - r I_3^0],
    M_rz = r dz [r0 I_3^0 - r I_3^1],
    M_rr = r [I_1^1 + (r0^2 + r^2) I_3^1 - r r0 (I_3^0 + I_3^2)].

On the axis (r0 = 0, m = 0) the series reduce to the closed forms of a point Stokeslet.
``ring_kernel_split`` returns the kernel as  M = reg - ln(m1) * lg  with reg and lg smooth
across m -> 1: the input of the singular (product) quadrature.
"""
from fractions import Fraction

import numpy as np

from .jit import jit
from .ellip import ellip_split

#: below this parameter m the Taylor series is used (24 terms reach 1e-17 relative)
M_SERIES = 0.2
N_SERIES = 28


def _series_coefficients(n_terms=N_SERIES):
    """Taylor coefficients in m of Q_p^n for (p, n) = (1,0), (1,1), (3,0), (3,1), (3,2)."""
    def c(j):  # Int_0^{pi/2} sin^{2j} t dt / (pi/2) = (1/2)_j / j!
        v = Fraction(1)
        for i in range(j):
            v *= Fraction(2 * i + 1, 2 * i + 2)
        return v

    def a(p, k):  # (p/2)_k / k!
        v = Fraction(1)
        for i in range(k):
            v *= Fraction(p + 2 * i, 2 * (i + 1))
        return v

    rows = []
    for p, n in ((1, 0), (1, 1), (3, 0), (3, 1), (3, 2)):
        row = []
        for k in range(n_terms):
            if n == 0:
                mom = c(k)
            elif n == 1:
                mom = 2 * c(k + 1) - c(k)
            else:
                mom = 4 * c(k + 2) - 4 * c(k + 1) + c(k)
            row.append(float(a(p, k) * mom) * np.pi / 2)
        rows.append(row[::-1])  # highest power first, for Horner
    return np.array(rows)


_SERIES = _series_coefficients()


@jit
def _series_moments(m):
    q = np.zeros(5)
    for i in range(5):
        acc = 0.0
        for c in _SERIES[i]:
            acc = acc * m + c
        q[i] = acc
    return q


@jit
def _kernel_series(r0, dz, r, rho2, m):
    q = _series_moments(m)
    rho = np.sqrt(rho2)
    f1 = 4.0 / rho
    f3 = f1 / rho2
    i10 = f1 * q[0]
    i11 = f1 * q[1]
    i30 = f3 * q[2]
    i31 = f3 * q[3]
    i32 = f3 * q[4]
    mzz = r * (i10 + dz * dz * i30)
    mzr = r * dz * (r0 * i31 - r * i30)
    mrz = r * dz * (r0 * i30 - r * i31)
    mrr = r * (i11 + (r0 * r0 + r * r) * i31 - r * r0 * (i30 + i32))
    return mzz, mzr, mrz, mrr


@jit
def _closed_coefficients(r0, dz, r, rho, delta2):
    """Coefficients (c_K, c_E) of K and E in each closed-form component."""
    dz2 = dz * dz
    # r^2 - r0^2 as a product: near the target (r ~ r0, dz -> 0) the sum dz^2 + r^2 - r0^2
    # would otherwise lose dz^2 to rounding
    diff2 = (r - r0) * (r + r0)
    sum2 = r * r + r0 * r0
    ed = 1.0 / delta2
    kzz = 4.0 * r / rho
    ezz = kzz * dz2 * ed
    kzr = -2.0 * dz / rho
    ezr = kzr * (diff2 - dz2) * ed
    krz = 2.0 * dz * r / (r0 * rho)
    erz = -krz * (dz2 + diff2) * ed
    pre = 2.0 / (r0 * rho)
    krr = pre * (2.0 * dz2 + sum2)
    err = -pre * (2.0 * dz2 * dz2 + 3.0 * dz2 * sum2 + diff2 * diff2) * ed
    return kzz, ezz, kzr, ezr, krz, erz, krr, err


@jit
def ring_kernel(r0, z0, r, z):
    """The ring kernel M (zz, zr, rz, rr) at target (r0, z0) from the ring (r, z).

    Undefined (infinite) when the target lies on the ring (r = r0, z = z0).
    """
    dz = z0 - z
    rho2 = (r + r0) ** 2 + dz * dz
    m = 4.0 * r * r0 / rho2
    if m < M_SERIES:
        return _kernel_series(r0, dz, r, rho2, m)
    delta2 = (r - r0) ** 2 + dz * dz
    m1 = delta2 / rho2
    pk, qk, pe, qe = ellip_split(m1)
    lm = np.log(m1)
    kk = pk - lm * qk
    ee = pe - lm * qe
    kzz, ezz, kzr, ezr, krz, erz, krr, err = _closed_coefficients(
        r0, dz, r, np.sqrt(rho2), delta2)
    return (kzz * kk + ezz * ee, kzr * kk + ezr * ee,
            krz * kk + erz * ee, krr * kk + err * ee)


@jit
def ring_kernel_split(r0, z0, r, z):
    """Split form of the closed-form kernel: M = reg - ln(m1) * lg, both smooth at m -> 1.

    Returns (reg, lg, rho2, delta2) with reg and lg arrays of 4 components. Valid for
    targets off the axis (r0 > 0); meant for m close to 1 (the singular quadrature).
    """
    dz = z0 - z
    rho2 = (r + r0) ** 2 + dz * dz
    delta2 = (r - r0) ** 2 + dz * dz
    m1 = delta2 / rho2
    pk, qk, pe, qe = ellip_split(m1)
    kzz, ezz, kzr, ezr, krz, erz, krr, err = _closed_coefficients(
        r0, dz, r, np.sqrt(rho2), delta2)
    reg = np.empty(4)
    lg = np.empty(4)
    reg[0] = kzz * pk + ezz * pe
    reg[1] = kzr * pk + ezr * pe
    reg[2] = krz * pk + erz * pe
    reg[3] = krr * pk + err * pe
    lg[0] = kzz * qk + ezz * qe
    lg[1] = kzr * qk + ezr * qe
    lg[2] = krz * qk + erz * qe
    lg[3] = krr * qk + err * qe
    return reg, lg, rho2, delta2
