"""Gauss-Legendre panel rules and the product-integration weights of the singular quadrature.

All rules live on the reference interval [-1, 1]:

* ``gauss_legendre(n)``: nodes and weights, exact for polynomials of degree 2n - 1;
* ``barycentric_weights(x)``: weights of the barycentric Lagrange formula on those nodes
  (Berrut & Trefethen, SIAM Rev. 46, 2004), used to interpolate a panel's data anywhere;
* ``interpolation_matrix(n, u)``: the interpolant of node values at arbitrary points;
* ``differentiation_matrix(x)``: D with (D f)_i = f'(x_i) for the interpolant of f;
* ``log_endpoint_weights(n)``: w^L with sum_k w^L_k p(x_k) = Int_{-1}^{1} ln((1+x)/2) p(x) dx
  exactly for deg p < n (product integration).  The moments are
  Int ln((1+x)/2) P_0 = -2 and Int ln((1+x)/2) P_k = (-1)^{k+1} 2 / (k (k+1)) for k >= 1.
"""
from functools import lru_cache

import numpy as np


@lru_cache(maxsize=None)
def gauss_legendre(n):
    """Gauss-Legendre nodes (ascending) and weights on [-1, 1]."""
    x, w = np.polynomial.legendre.leggauss(n)
    return x, w


@lru_cache(maxsize=None)
def barycentric_weights(n):
    """Barycentric weights of the n Gauss-Legendre nodes, scaled to max |w| = 1."""
    x, _ = gauss_legendre(n)
    diff = x[:, None] - x[None, :]
    np.fill_diagonal(diff, 1.0)
    w = 1.0 / np.prod(diff, axis=1)
    return w / np.max(np.abs(w))


def interpolation_matrix(n, u):
    """L with (L f)_k = the degree n-1 interpolant of f (given on the n Gauss-Legendre
    nodes) at u_k in [-1, 1] (barycentric formula; exact at the nodes)."""
    x, _ = gauss_legendre(n)
    bw = barycentric_weights(n)
    u = np.atleast_1d(np.asarray(u, dtype=float))
    diff = u[:, None] - x[None, :]
    exact = np.abs(diff) < 1e-15
    t = bw[None, :] / np.where(exact, 1.0, diff)
    mat = t / t.sum(axis=1, keepdims=True)
    rows = np.any(exact, axis=1)
    mat[rows] = exact[rows]
    return mat


@lru_cache(maxsize=None)
def differentiation_matrix(n):
    """Spectral differentiation matrix on the Gauss-Legendre nodes (negative-sum trick)."""
    x, _ = gauss_legendre(n)
    bw = barycentric_weights(n)
    diff = x[:, None] - x[None, :]
    np.fill_diagonal(diff, 1.0)
    d = (bw[None, :] / bw[:, None]) / diff
    np.fill_diagonal(d, 0.0)
    np.fill_diagonal(d, -d.sum(axis=1))
    return d


def _legendre_table(n, x):
    """P_k(x_j) for k < n (rows k)."""
    p = np.zeros((n, len(x)))
    p[0] = 1.0
    if n > 1:
        p[1] = x
    for k in range(1, n - 1):
        p[k + 1] = ((2 * k + 1) * x * p[k] - k * p[k - 1]) / (k + 1)
    return p


@lru_cache(maxsize=None)
def log_endpoint_weights(n):
    """Weights for Int_{-1}^{1} ln((1 + x)/2) p(x) dx on the Gauss-Legendre nodes."""
    x, w = gauss_legendre(n)
    k = np.arange(n)
    moments = np.where(k == 0, -2.0, (-1.0) ** (k + 1) * 2.0 / np.maximum(k * (k + 1), 1))
    p = _legendre_table(n, x)
    # p(x) = sum_k c_k P_k with c_k = (2k+1)/2 sum_j w_j P_k(x_j) p(x_j)
    return w * (((2 * k + 1) / 2.0 * moments) @ p)


def legendre_coefficients(values):
    """Legendre coefficients of the interpolant of ``values`` (last axis: the n GL nodes)."""
    values = np.asarray(values, dtype=float)
    n = values.shape[-1]
    x, w = gauss_legendre(n)
    p = _legendre_table(n, x)
    k = np.arange(n)
    return (values * w) @ p.T * ((2 * k + 1) / 2.0)
