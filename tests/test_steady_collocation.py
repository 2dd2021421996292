"""Gauss-Legendre collocation of first-order BVPs (tether.steady.collocation).

The integration matrix is exact on polynomials; a linear BVP with an unknown parameter and a
closed-form solution converges at the Gauss orders (2n at panel ends and for the parameter,
n + 1 at the collocation nodes); the sparse Jacobian equals the complex-step derivative of
the residual.
"""
import numpy as np
import pytest
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from tether.steady.collocation import (Layout, Mesh, collocation_jacobian, collocation_residual,
                                integration_matrix)
from tether.bie.quadrature import gauss_legendre

from helpers import observed_order


@pytest.mark.parametrize("n", [1, 2, 4, 8, 16])
def test_integration_matrix_exact_on_polynomials(n):
    # A_ij = Int_{-1}^{x_i} l_j: exact for every monomial of degree < n (measured <= 1e-15)
    A = integration_matrix(n)
    x, w = gauss_legendre(n)
    for d in range(n):
        exact = (x ** (d + 1) - (-1.0) ** (d + 1)) / (d + 1)
        assert np.max(np.abs(A @ x ** d - exact)) < 5e-15
    # the row sums integrate 1; a full-panel integral would use the weights w
    assert np.max(np.abs(A.sum(axis=1) - (x + 1))) < 5e-15
    assert abs(w.sum() - 2) < 1e-14


K = 3.0


def _exact(s):
    """y1' = y2, y2' = -K^2 y1 + p; y1(0) = 0, y2(0) = 1, y1(1) = 0 (fixes p)."""
    p = -K * np.sin(K) / (1 - np.cos(K))
    y1 = np.sin(K * s) / K - p / K ** 2 * np.cos(K * s) + p / K ** 2
    y2 = np.cos(K * s) + p / K * np.sin(K * s)
    return np.stack([y1, y2], axis=-1), p


def _solve_linear_bvp(breaks, n):
    mesh = Mesh(np.asarray(breaks, dtype=float), n)
    lay = Layout(mesh, 2, 1)
    P = mesh.n_panels

    def F(nodes, p):
        return np.stack([nodes[..., 1], -K * K * nodes[..., 0] + p[0]], axis=-1)

    def residual(X):
        ends, nodes, p = lay.split(X)
        return np.concatenate([collocation_residual(lay, ends, nodes, F(nodes, p)),
                               [ends[0, 0], ends[-1, 0], ends[0, 1] - 1.0]])

    JF = np.zeros((P, n, 2, 2))
    JF[..., 0, 1] = 1.0
    JF[..., 1, 0] = -K * K
    dFdp = np.zeros((P, n, 2, 1))
    dFdp[..., 1, 0] = 1.0
    bc = sps.csr_matrix((np.ones(3), ([0, 1, 2], [lay.end_index(0, 0), lay.end_index(P, 0),
                                                  lay.end_index(0, 1)])), shape=(3, lay.size))
    J = sps.vstack([collocation_jacobian(lay, JF, dFdp), bc]).tocsc()
    X0 = np.zeros(lay.size)
    X = X0 + spla.spsolve(J, -residual(X0))     # linear problem: one Newton step is exact
    assert np.max(np.abs(residual(X))) < 1e-13
    ends, nodes, p = lay.split(X)
    y_ends, p_exact = _exact(mesh.breaks)
    y_nodes, _ = _exact(mesh.nodes)
    return (np.max(np.abs(ends - y_ends)), np.max(np.abs(nodes - y_nodes)),
            abs(p[0] - p_exact), float(np.max(mesh.h)))


@pytest.mark.parametrize("n", [1, 2, 3])
@pytest.mark.parametrize("grading", [1.0, 1.5])
def test_linear_bvp_converges_at_gauss_orders(n, grading):
    # measured orders (panel ends / nodes / parameter), 2..32 panels: uniform n = 1: 1.87 /
    # 1.82 / 1.92, n = 2: 3.94 / 2.97 / 3.96, n = 3: 5.96 / 3.90 / 5.97; graded panels
    # (breaks = linspace^1.5): 1.94 / 1.67 / 1.96, 4.10 / 3.14 / 4.08, 6.19 / 3.79 / 6.18.
    # n = 1 is the box (midpoint) scheme of the feasibility study.
    out = np.array([_solve_linear_bvp(np.linspace(0, 1, P + 1) ** grading, n)
                    for P in (2, 4, 8, 16, 32)])
    h = out[:, 3]
    p_ends, p_nodes, p_par = (observed_order(h, out[:, j]) for j in range(3))
    assert abs(p_ends - 2 * n) < 0.3, (p_ends, out[:, 0])
    assert abs(p_par - 2 * n) < 0.3, (p_par, out[:, 2])
    assert abs(p_nodes - (n + 1)) < 0.4, (p_nodes, out[:, 1])


def test_high_order_reaches_rounding():
    # n = 16 (the stationary solver's default) on 4 panels: exact to rounding
    e_ends, e_nodes, e_par, _ = _solve_linear_bvp(np.linspace(0, 1, 5), 16)
    assert max(e_ends, e_nodes, e_par) < 1e-13


def test_sparse_jacobian_matches_complex_step():
    # nonlinear F(y, p) = (y2^2 + p1, sin(y1) p2 + y1 y2): the assembled sparse Jacobian
    # against the complex-step derivative of collocation_residual (measured 1e-16)
    rng = np.random.default_rng(7)
    mesh = Mesh(np.array([0.0, 0.2, 0.5, 0.55, 1.0]), 5)
    lay = Layout(mesh, 2, 2)
    X = rng.standard_normal(lay.size)

    def F(nodes, p):
        y1, y2 = nodes[..., 0], nodes[..., 1]
        return np.stack([y2 * y2 + p[0], np.sin(y1) * p[1] + y1 * y2], axis=-1)

    def res(X):
        ends, nodes, p = lay.split(X)
        return collocation_residual(lay, ends, nodes, F(nodes, p))

    ends, nodes, p = lay.split(X)
    y1, y2 = nodes[..., 0], nodes[..., 1]
    JF = np.zeros(nodes.shape + (2,))
    JF[..., 0, 1] = 2 * y2
    JF[..., 1, 0] = np.cos(y1) * p[1] + y2
    JF[..., 1, 1] = y1
    dFdp = np.zeros(nodes.shape + (2,))
    dFdp[..., 0, 0] = 1.0
    dFdp[..., 1, 1] = np.sin(y1)
    J = collocation_jacobian(lay, JF, dFdp).toarray()
    Jcs = np.empty_like(J)
    for j in range(lay.size):
        Xc = X.astype(complex)
        Xc[j] += 1e-30j
        Jcs[:, j] = res(Xc).imag / 1e-30
    assert np.max(np.abs(J - Jcs)) < 1e-13
