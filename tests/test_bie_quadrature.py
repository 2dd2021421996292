"""Panel rules: exactness of Gauss-Legendre, product-log weights and differentiation."""
import mpmath as mp
import numpy as np
import pytest

from tether.bie.quadrature import differentiation_matrix, gauss_legendre, legendre_coefficients, \
    log_endpoint_weights


@pytest.mark.parametrize("n", [4, 8, 16, 24])
def test_log_endpoint_weights_exact_for_polynomials(n):
    x, _ = gauss_legendre(n)
    wl = log_endpoint_weights(n)
    mp.mp.dps = 30
    for deg in range(n):
        ref = float(mp.quad(lambda t: mp.log((1 + t) / 2) * t ** deg, [-1, 0, 1]))
        assert abs(wl @ x ** deg - ref) < 1e-14


def test_log_weights_converge_on_smooth_times_log():
    # Int_{-1}^{1} ln((1+x)/2) cos(x) dx, error falls geometrically with n
    mp.mp.dps = 30
    ref = float(mp.quad(lambda t: mp.log((1 + t) / 2) * mp.cos(t), [-1, 0, 1]))
    errs = [abs(log_endpoint_weights(n) @ np.cos(gauss_legendre(n)[0]) - ref)
            for n in (4, 8, 16)]
    assert errs[0] > 1e-5 and errs[1] < 1e-7 and errs[2] < 1e-14


@pytest.mark.parametrize("n", [6, 16])
def test_differentiation_and_coefficients(n):
    x, _ = gauss_legendre(n)
    d = differentiation_matrix(n)
    assert np.max(np.abs(d @ x ** (n - 1) - (n - 1) * x ** (n - 2))) < 1e-12
    c = legendre_coefficients(np.polynomial.legendre.legval(x, [0.5, 0, -2.0]))
    assert np.allclose(c[:3], [0.5, 0, -2.0], atol=1e-14) and np.max(np.abs(c[3:])) < 1e-14
