"""Complete elliptic integrals K(m), E(m) in a logarithmically split form (numba).

With the complementary parameter ``m1 = 1 - m`` (0 < m1 <= 1), the Cephes minimax forms
(S. L. Moshier, Cephes ``ellpk``/``ellpe``; the same coefficients as ``scipy.special``) are

    K(m) = P_K(m1) - ln(m1) Q_K(m1),        E(m) = P_E(m1) - ln(m1) m1 Q_E(m1),

accurate to about 3e-16 relative on the whole of [0, 1) (tested against mpmath in
``tests/test_bie_ellip.py``). The split is what the boundary-integral quadrature needs: the
coefficient of ln(m1) is smooth, so the logarithmic singularity of the Stokes ring kernel
(m -> 1 when a source ring meets the target point) can be integrated analytically
(product integration) while the rest is integrated by Gauss-Legendre quadrature.

Dimensionless throughout; ``m`` is the parameter (not the modulus k, m = k^2).
"""
import numpy as np

from .jit import jit

_PK = np.array([
    1.37982864606273237150e-4, 2.28025724005875567385e-3, 7.97404013220415179367e-3,
    9.85821379021226008714e-3, 6.87489687449949877925e-3, 6.18901033637687613229e-3,
    8.79078273952743772254e-3, 1.49380448916805252718e-2, 3.08851465246711995998e-2,
    9.65735902811690126535e-2, 1.38629436111989062502e0])
_QK = np.array([
    2.94078955048598507511e-5, 9.14184723865917226571e-4, 5.94058303753167793257e-3,
    1.54850516649762399335e-2, 2.39089602715924892727e-2, 3.01204715227604046988e-2,
    3.73774314173823228969e-2, 4.88280347570998239232e-2, 7.03124996963957469739e-2,
    1.24999999999870820058e-1, 4.99999999999999999821e-1])
_PE = np.array([
    1.53552577301013293365e-4, 2.50888492163602060990e-3, 8.68786816565889628429e-3,
    1.07350949056076193403e-2, 7.77395492516787092951e-3, 7.58395289413514708519e-3,
    1.15688436810574127319e-2, 2.18317996015557253103e-2, 5.68051945617860553470e-2,
    4.43147180560990850618e-1, 1.00000000000000000299e0])
_QE = np.array([
    3.27954898576485872656e-5, 1.00962792679356715133e-3, 6.50609489976927491433e-3,
    1.68862163993311317300e-2, 2.61769742454493659583e-2, 3.34833904888224918614e-2,
    4.27180926518931511717e-2, 5.85936634471101055642e-2, 9.37499997197644278445e-2,
    2.49999999999888314361e-1])


@jit
def _horner(coef, x):
    acc = 0.0
    for c in coef:
        acc = acc * x + c
    return acc


@jit
def ellip_split(m1):
    """Return (P_K, Q_K, P_E, Q_E) with K = P_K - ln(m1) Q_K and E = P_E - ln(m1) Q_E.

    ``Q_E`` already includes the factor m1. Valid for 0 <= m1 <= 1.
    """
    return (_horner(_PK, m1), _horner(_QK, m1),
            _horner(_PE, m1), m1 * _horner(_QE, m1))


@jit
def ellipk_m1(m1):
    """K(1 - m1): complete elliptic integral of the first kind, from the complement m1."""
    if m1 <= 0.0:
        return np.inf
    pk, qk, _, _ = ellip_split(m1)
    return pk - np.log(m1) * qk


@jit
def ellipe_m1(m1):
    """E(1 - m1): complete elliptic integral of the second kind, from the complement m1."""
    if m1 <= 0.0:
        return 1.0
    _, _, pe, qe = ellip_split(m1)
    return pe - np.log(m1) * qe


@jit
def ellipk(m):
    """K(m) for 0 <= m < 1. Prefer :func:`ellipk_m1` when 1 - m is known directly."""
    return ellipk_m1(1.0 - m)


@jit
def ellipe(m):
    """E(m) for 0 <= m <= 1."""
    return ellipe_m1(1.0 - m)
