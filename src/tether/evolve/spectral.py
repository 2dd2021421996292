r"""The Fourier grid of the time stepper: a polar parameter with built-in pole regularity.

The time-dependent solver (:mod:`tether.evolve.stepper`) represents the meridian by a
parameter theta in [0, pi] (bottom pole theta = 0, top pole theta = pi) on the shifted
uniform grid

    theta_j = pi (j + 1/2) / N,    j = 0 .. N-1   (no node on the poles),

with r odd and z even about both poles (the meridian reflected through the axis is a smooth
2 pi-periodic closed curve), so

    r(theta) = sum_{k=1}^{N-1} b_k sin(k theta),   z(theta) = sum_{k=0}^{N-1} a_k cos(k theta)

(DST-II / DCT-II coefficients of the grid values; the sine Nyquist mode is projected out).
Regularity at the poles is built in, and -- unlike per-panel polynomials -- the curve and all
its derivatives are continuous everywhere, which the 4th-order bending operator needs: a
piecewise-polynomial shape would let panels develop kinks that no bending force resists.
The tension gamma (even) lives on the same grid.  Derivatives are exact derivatives of the
trigonometric interpolant (dense matrices).

The single layer is evaluated with the validated panel quadrature of
:mod:`tether.bie.single_layer`: panels uniform in theta (``q`` grid intervals each) carry
n = 16 Gauss-Legendre nodes at which r, z, dr/du, dz/du and Df are the exact values of the
trigonometric interpolants (:class:`SpectralBasis` holds those evaluation matrices);
velocities come back to the grid by the panels' Lagrange interpolation.
"""
from functools import lru_cache

import numpy as np

from ..bie.quadrature import gauss_legendre, interpolation_matrix


class SpectralBasis:
    """Dense operators of the shifted Fourier grid of N nodes and its GL panels."""

    def __init__(self, N, q=8, n=16):
        if N < 8 or N % q:
            raise ValueError(f"grid size N = {N} must be >= 8 and a multiple of q = {q}")
        self.N, self.q, self.n = N, q, n
        self.P = N // q
        th = np.pi * (np.arange(N) + 0.5) / N
        self.theta = th
        self.k_sin = np.arange(1, N, dtype=float)
        self.k_cos = np.arange(0, N, dtype=float)
        # k theta_j reduced exactly modulo 2 pi (integer arithmetic): the basis matrices are
        # then correct to rounding, and the derivative matrices lose only eps N^p
        j2 = 2 * np.arange(N) + 1
        self._ang = lambda k: (np.pi / (2 * N)) * np.mod(np.outer(j2, k.astype(np.int64)),
                                                         4 * N)
        self.A_sin = (2.0 / N) * np.sin(self._ang(self.k_sin)).T
        A_cos = (2.0 / N) * np.cos(self._ang(self.k_cos)).T
        A_cos[0] *= 0.5
        self.A_cos = A_cos
        self.Ds = [self._grid_sin(p) for p in range(3)]   # on odd functions
        self.Dc = [self._grid_cos(p) for p in range(3)]   # on even functions
        # division of an odd function by sin(theta), done on the coefficients (exact for
        # the interpolant; no 0/0 near the poles): f = sin(t) sum_k c_k cos(k t) with
        # b_1 = c_0 - c_2/2, b_m = (c_{m-1} - c_{m+1})/2, solved backwards
        rec = np.zeros((N + 1, N - 1))            # rows c_0..c_N, columns b_1..b_{N-1}
        for m in range(N - 1, 1, -1):             # c_{m-1} = 2 b_m + c_{m+1}
            rec[m - 1] = rec[m + 1]
            rec[m - 1, m - 1] += 2.0
        rec[0] = 0.5 * rec[2]
        rec[0, 0] += 1.0
        self.Vs = np.cos(self._ang(np.arange(N - 1))) @ rec[:N - 1] @ self.A_sin
        self.VsDc1 = self.Vs @ self.Dc[1]
        self.sin_theta = np.sin(th)
        # quadrature of odd functions on [0, pi]: Int sin(k t) = (1 - cos k pi)/k
        kk = self.k_sin
        self.w_odd = ((1.0 - np.cos(kk * np.pi)) / kk) @ self.A_sin
        # Gauss-Legendre panels, uniform in theta
        x, w = gauss_legendre(n)
        half = 0.5 * np.pi / self.P
        mids = (np.arange(self.P) + 0.5) * 2.0 * half
        self.half = half
        self.theta_gl = mids[:, None] + half * x[None, :]
        tg = self.theta_gl.ravel()
        self.M = tg.size
        self.Es0, self.Es1 = self.eval_sin(tg, 0), self.eval_sin(tg, 1)
        self.Ec0, self.Ec1 = self.eval_cos(tg, 0), self.eval_cos(tg, 1)
        # grid values from GL node values: Lagrange interpolation on each panel.  The q grid
        # nodes of every panel sit at the same local coordinates u_i = (2 i + 1) / q - 1
        # (grid and panels are both uniform in theta), so one (q, n) matrix serves all
        # panels and the interpolation is a batched product
        self.Ip_local = interpolation_matrix(n, (2.0 * np.arange(q) + 1.0) / q - 1.0)

    def _grid_sin(self, p):
        k = self.k_sin
        return (k ** p * np.sin(self._ang(k) + 0.5 * p * np.pi)) @ self.A_sin

    def _grid_cos(self, p):
        k = self.k_cos
        return (k ** p * np.cos(self._ang(k) + 0.5 * p * np.pi)) @ self.A_cos

    # -- evaluation of interpolants and derivatives at arbitrary parameters
    def eval_sin(self, t, p=0):
        """Matrix mapping grid values of an odd function to its p-th derivative at t."""
        k = self.k_sin
        return (k ** p * np.sin(np.outer(np.atleast_1d(t), k) + 0.5 * p * np.pi)) @ self.A_sin

    def eval_cos(self, t, p=0):
        k = self.k_cos
        return (k ** p * np.cos(np.outer(np.atleast_1d(t), k) + 0.5 * p * np.pi)) @ self.A_cos

    def grid_from_gl(self, values_gl):
        """Grid values from values at the GL nodes (last axis or flat of length M)."""
        v = np.asarray(values_gl).reshape(self.P, self.n)
        return (v @ self.Ip_local.T).reshape(self.N)

    def ip_matrix_left(self, A):
        """Ip @ A for a matrix A with M rows (panel-local rows, cheap)."""
        C = A.shape[1]
        return np.matmul(self.Ip_local, A.reshape(self.P, self.n, C)).reshape(self.N, C)


@lru_cache(maxsize=8)
def basis(N, q=8, n=16):
    """The (cached) :class:`SpectralBasis` of N grid nodes, q per panel, n GL nodes."""
    return SpectralBasis(N, q, n)


def sin_coefficients(B, f):
    """Coefficients b_1..b_{N-1} of the sine series of the odd grid function f."""
    return B.A_sin @ f


def cos_coefficients(B, f):
    """Coefficients a_0..a_{N-1} of the cosine series of the even grid function f."""
    return B.A_cos @ f


def synth_sin(B, b):
    """Grid values of the sine series with coefficients b (inverse of sin_coefficients)."""
    return np.sin(B._ang(B.k_sin)) @ b


def synth_cos(B, a):
    """Grid values of the cosine series with coefficients a (inverse of cos_coefficients)."""
    return np.cos(B._ang(B.k_cos)) @ a


def cos_series(a, t, p=0):
    """p-th derivative in theta of the cosine series sum_k a_k cos(k theta) at t."""
    k = np.arange(len(a), dtype=float)
    return (k ** p * np.cos(np.outer(t, k) + 0.5 * p * np.pi)) @ a


def cos_primitive(a, t):
    """Int_0^t of the cosine series with coefficients a."""
    k = np.arange(1, len(a), dtype=float)
    return a[0] * t + np.sin(np.outer(t, k)) @ (a[1:] / k)
