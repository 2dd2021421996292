r"""Gauss-Legendre collocation of first-order boundary-value problems on panels.

Solves y'(sigma) = F(y(sigma), sigma, p) on [0, 1] split into panels, with unknown
parameters p, by collocation at the n Gauss-Legendre nodes of every panel (the implicit
Gauss Runge-Kutta method of order 2n at panel ends, n + 1 inside; the box scheme (the
implicit midpoint rule on each panel) is its n = 1 member):

    Y_{k,i} = y_k + (h_k / 2) sum_j A_ij F(Y_{k,j}),     A_ij = Int_{-1}^{x_i} l_j(x) dx,
    y_{k+1} = y_k + (h_k / 2) sum_j w_j  F(Y_{k,j}),

with y_k the values at the panel ends.  Unknown vector, panel by panel:
[y_0, Y_0 (n x m), y_1, Y_1, ..., y_P, p].  Equations: the collocation equations panel by
panel, then the boundary conditions (supplied by the caller).  The Jacobian is assembled
sparse from per-node Jacobians dF/dy (m x m) and dF/dp.

The right-hand side is never evaluated at panel ends, so singular points of F at sigma = 0
or 1 (the poles of a meridian, where r = 0) need no special treatment.
"""
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse as sp

from ..bie.quadrature import _legendre_table, gauss_legendre, interpolation_matrix


@lru_cache(maxsize=None)
def integration_matrix(n):
    """A_ij = Int_{-1}^{x_i} l_j(x) dx for the Lagrange basis l_j on the n GL nodes."""
    x, w = gauss_legendre(n)
    p_nodes = _legendre_table(n, x)            # P_k(x_j)
    p_ext = _legendre_table(n + 1, x)          # up to P_n(x_i)
    integ = np.zeros((n, n))                   # I_k(x_i) = Int_{-1}^{x_i} P_k
    integ[0] = x + 1.0
    for k in range(1, n):
        integ[k] = (p_ext[k + 1] - p_ext[k - 1]) / (2 * k + 1)
    k = np.arange(n)
    coef = ((2 * k + 1) / 2.0)[:, None] * p_nodes * w[None, :]   # c_kj
    return integ.T @ coef


@dataclass
class Mesh:
    """Panels [breaks[k], breaks[k+1]] of [0, 1] with n Gauss-Legendre nodes each."""

    breaks: np.ndarray
    n: int

    @property
    def n_panels(self):
        return len(self.breaks) - 1

    @property
    def h(self):
        return np.diff(self.breaks)

    @property
    def nodes(self):
        x, _ = gauss_legendre(self.n)
        a = self.breaks[:-1, None]
        return a + 0.5 * self.h[:, None] * (1.0 + x[None, :])

    def interpolate(self, values, sigma):
        """Panel polynomials of node ``values`` (panels, n, ...) at points ``sigma`` in
        [0, 1] (any shape); returns an array of shape sigma.shape + values.shape[2:]."""
        sigma = np.asarray(sigma, dtype=float)
        sig = np.clip(sigma.ravel(), 0.0, 1.0)
        k = np.clip(np.searchsorted(self.breaks, sig, side="right") - 1, 0, self.n_panels - 1)
        u = 2.0 * (sig - self.breaks[k]) / self.h[k] - 1.0
        L = interpolation_matrix(self.n, u)
        out = np.einsum("mj,mj...->m...", L, values[k])
        return out.reshape(sigma.shape + values.shape[2:])


class Layout:
    """Index bookkeeping of the collocation unknowns for m components and q parameters."""

    def __init__(self, mesh, m, q):
        self.mesh, self.m, self.q = mesh, m, q
        P, n = mesh.n_panels, mesh.n
        self.stride = m * (n + 1)
        self.n_state = P * self.stride + m
        self.size = self.n_state + q
        self.n_colloc = P * self.stride

    def split(self, X):
        """(ends (P+1, m), nodes (P, n, m), params (q,)) views of the unknown vector."""
        P, n, m = self.mesh.n_panels, self.mesh.n, self.m
        body = X[:P * self.stride].reshape(P, n + 1, m)
        ends = np.concatenate([body[:, 0, :], X[P * self.stride:self.n_state][None, :]], axis=0)
        return ends, body[:, 1:, :], X[self.n_state:]

    def join(self, ends, nodes, params):
        body = np.concatenate([ends[:-1, None, :], nodes], axis=1).reshape(-1)
        return np.concatenate([body, ends[-1], np.atleast_1d(params)])

    def end_index(self, k, comp):
        return k * self.stride + comp if k < self.mesh.n_panels else \
            self.mesh.n_panels * self.stride + comp

    def node_index(self, k, i, comp):
        return k * self.stride + self.m * (1 + i) + comp

    def param_index(self, j):
        return self.n_state + j


def collocation_residual(layout, ends, nodes, F):
    """Collocation residual (length P m (n+1)) for F at the nodes, shape (P, n, m)."""
    mesh = layout.mesh
    A = integration_matrix(mesh.n)
    _, w = gauss_legendre(mesh.n)
    half = 0.5 * mesh.h[:, None, None]
    node_res = nodes - ends[:-1, None, :] - half * np.einsum("ij,kjc->kic", A, F)
    end_res = ends[1:] - ends[:-1] - half[:, 0] * np.einsum("j,kjc->kc", w, F)
    return np.concatenate([node_res, end_res[:, None, :]], axis=1).reshape(-1)


def collocation_jacobian(layout, JF, dFdp):
    """Sparse Jacobian of :func:`collocation_residual` (rows: collocation equations).

    JF: (P, n, m, m) with JF[k, j, a, b] = dF_a/dy_b at node (k, j); dFdp: (P, n, m, q).
    Entries (row, column, value) by block: the node equations', the end equations', the
    parameters' columns.
    """
    blocks = (_node_equation_entries(layout, JF) + _end_equation_entries(layout, JF)
              + _parameter_entries(layout, dFdp))
    rows = np.concatenate([r for r, _, _ in blocks])
    cols = np.concatenate([c for _, c, _ in blocks])
    vals = np.concatenate([v for _, _, v in blocks])
    return sp.csr_matrix((vals, (rows, cols)), shape=(layout.n_colloc, layout.size))


def _node_equation_entries(layout, JF):
    """(rows, cols, vals) of the node equations Y_{k,i} - y_k - half sum_j A_ij F(Y_{k,j})
    in the state's columns: d/dY_{k,j} = delta_ij I - half A_ij JF_kj, d/dy_k = -I."""
    mesh = layout.mesh
    P, n, m = mesh.n_panels, mesh.n, layout.m
    A = integration_matrix(n)
    stride = layout.stride
    k = np.arange(P)
    half = 0.5 * mesh.h
    a_idx = np.arange(m)
    # rows: k*stride + i*m + a ; cols: k*stride + m*(1+j) + b
    blk = -half[:, None, None, None, None] * A[None, :, :, None, None] * JF[:, None, :, :, :]
    ii, jj, aa, bb = np.meshgrid(np.arange(n), np.arange(n), a_idx, a_idx, indexing="ij")
    r0 = (k[:, None, None, None, None] * stride + ii[None] * m + aa[None])
    c0 = (k[:, None, None, None, None] * stride + m * (1 + jj[None]) + bb[None])
    kk, ii, aa = np.meshgrid(k, np.arange(n), a_idx, indexing="ij")
    node_rows = (kk * stride + ii * m + aa).ravel()
    return [(r0.ravel(), c0.ravel(), blk.ravel()),
            (node_rows, (kk * stride + m * (1 + ii) + aa).ravel(), np.ones(kk.size)),
            (node_rows, (kk * stride + aa).ravel(), -np.ones(kk.size))]


def _end_equation_entries(layout, JF):
    """(rows, cols, vals) of the end equations y_{k+1} - y_k - half sum_j w_j F(Y_{k,j})
    in the state's columns (rows k*stride + n*m + a)."""
    mesh = layout.mesh
    P, n, m = mesh.n_panels, mesh.n, layout.m
    _, w = gauss_legendre(n)
    stride = layout.stride
    k = np.arange(P)
    half = 0.5 * mesh.h
    a_idx = np.arange(m)
    kk, jj, aa, bb = np.meshgrid(k, np.arange(n), a_idx, a_idx, indexing="ij")
    jf = ((kk * stride + n * m + aa).ravel(), (kk * stride + m * (1 + jj) + bb).ravel(),
          (-half[:, None, None, None] * w[None, :, None, None] * JF).ravel())
    kk, aa = np.meshgrid(k, a_idx, indexing="ij")
    end_rows = (kk * stride + n * m + aa).ravel()
    # y_{k+1}: the next panel's first end, or the last end after the last panel
    nxt = np.where(kk + 1 < P, (kk + 1) * stride + aa, P * stride + aa)
    return [jf, (end_rows, (kk * stride + aa).ravel(), -np.ones(kk.size)),
            (end_rows, nxt.ravel(), np.ones(kk.size))]


def _parameter_entries(layout, dFdp):
    """(rows, cols, vals) of all collocation equations in the parameters' columns (none
    without parameters)."""
    mesh = layout.mesh
    P, n, m, q = mesh.n_panels, mesh.n, layout.m, layout.q
    if not q:
        return []
    A = integration_matrix(n)
    _, w = gauss_legendre(n)
    half = 0.5 * mesh.h
    dp_nodes = -half[:, None, None, None] * np.einsum("ij,kjcq->kicq", A, dFdp)
    dp_end = -half[:, None, None] * np.einsum("j,kjcq->kcq", w, dFdp)
    full = np.concatenate([dp_nodes, dp_end[:, None]], axis=1)  # (P, n+1, m, q)
    r_idx = np.arange(P * layout.stride).reshape(P, n + 1, m)
    rr = np.broadcast_to(r_idx[..., None], full.shape)
    cc = np.broadcast_to(layout.n_state + np.arange(q), full.shape)
    return [(rr.ravel(), cc.ravel(), full.ravel())]
