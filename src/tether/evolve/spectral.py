r"""Globally smooth meridians for time stepping: a Fourier grid in a polar parameter.

The time-dependent solver (:mod:`tether.evolve`) represents the meridian by a parameter
theta in [0, pi] (bottom pole theta = 0, top pole theta = pi) on the shifted uniform grid

    theta_j = pi (j + 1/2) / N,    j = 0 .. N-1   (no node on the poles),

with r odd and z even about both poles (the meridian reflected through the axis is a smooth
2 pi-periodic closed curve), so

    r(theta) = sum_{k=1}^{N-1} b_k sin(k theta),   z(theta) = sum_{k=0}^{N-1} a_k cos(k theta)

(DST-II / DCT-II coefficients of the grid values; the sine Nyquist mode is projected out).
Regularity at the poles is built in, and -- unlike per-panel polynomials -- the curve and all
its derivatives are continuous everywhere, which the 4th-order bending operator needs: a
piecewise-polynomial shape would let panels develop kinks that no bending force resists.
The tension gamma (even) lives on the same grid.

Derivatives are exact derivatives of the trigonometric interpolant (dense matrices).  The
physics (BRIEF.md sections 2-3, signs as in :mod:`tether.membrane`), at the grid nodes:

    g = |x_theta|,  tau = (r_theta, z_theta)/g,  n = (z_theta, -r_theta)/g,
    c_m = (r_theta z_thth - z_theta r_thth)/g^3,  c_phi = z_theta/(g r),
    H = -(c_m + c_phi)/2,  K = c_m c_phi,  dH/ds = H_theta/g,
    Lap_s H = (r dH/ds)_theta / (g r),
    Df = j_n n + j_t tau,  j_n = -2 gamma H + 2 Lap_s H + 4 H (H^2 - K) + Bo (z - z_ref),
    j_t = -d gamma/ds,
    div_s u = tau . u_theta / g + u_r / r.

(z_ref: any constant -- Bo z_ref n carries no velocity on a closed surface; the centroid is
used.)  Units: BRIEF.md (R0, kappa, eta).

The single layer is evaluated with the validated panel quadrature of
:mod:`tether.single_layer`: panels uniform in theta (``q`` grid intervals each) carry n = 16
Gauss-Legendre nodes at which r, z, dr/du, dz/du and Df are the exact values of the
trigonometric interpolants; velocities come back to the grid by the panels' Lagrange
interpolation.  With an equidistributing parametrisation (:func:`equidistribute`) uniform
panels in theta are adapted panels in arclength.

:class:`Dual` is forward-mode differentiation with dense Jacobians, used for the exact
linearisation of the bending and tension force about the current shape (the semi-implicit
step of :mod:`tether.evolve`).
"""
from functools import lru_cache

import numpy as np

from ..surface.meridian import Meridian
from ..bie.quadrature import gauss_legendre, interpolation_matrix


# ---------------------------------------------------------------------------- basis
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
    return SpectralBasis(N, q, n)


# ---------------------------------------------------------------------------- forward mode
class Dual:
    """Value (N,) and dense Jacobian (N, m) for forward-mode differentiation."""

    __slots__ = ("v", "d")
    __array_ufunc__ = None   # numpy arrays defer to Dual's reflected operators

    def __init__(self, v, d):
        self.v, self.d = v, d

    @staticmethod
    def _parts(o):
        return (o.v, o.d) if isinstance(o, Dual) else (np.asarray(o), None)

    def __add__(self, o):
        v, d = self._parts(o)
        return Dual(self.v + v, self.d if d is None else self.d + d)

    __radd__ = __add__

    def __neg__(self):
        return Dual(-self.v, -self.d)

    def __sub__(self, o):
        v, d = self._parts(o)
        return Dual(self.v - v, self.d if d is None else self.d - d)

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        v, d = self._parts(o)
        dd = self.d * v[..., None] if np.ndim(v) else self.d * v
        if d is not None:
            dd = dd + d * self.v[:, None]
        return Dual(self.v * v, dd)

    __rmul__ = __mul__

    def __truediv__(self, o):
        v, d = self._parts(o)
        inv = 1.0 / v
        out = Dual(self.v * inv, self.d * (inv[..., None] if np.ndim(inv) else inv))
        if d is not None:
            out.d = out.d - d * (self.v * inv * inv)[:, None]
        return out

    def __rtruediv__(self, o):
        inv = 1.0 / self.v
        return Dual(o * inv, -self.d * (o * inv * inv)[:, None])

    def __pow__(self, p):
        return Dual(self.v ** p, self.d * (p * self.v ** (p - 1))[:, None])

    def sqrt(self):
        s = np.sqrt(self.v)
        return Dual(s, self.d * (0.5 / s)[:, None])


def _apply(D, x):
    return Dual(D @ x.v, D @ x.d) if isinstance(x, Dual) else D @ x


def _sqrt(x):
    return x.sqrt() if isinstance(x, Dual) else np.sqrt(x)


# ---------------------------------------------------------------------------- mechanics
def shape_terms(B, r, z, gamma, bond, zref, with_jacobian=False):
    """Traction jump Df = (Df_r, Df_z) on the grid and, optionally, its Jacobian.

    ``gamma`` is held fixed; with ``with_jacobian`` the result carries d Df / d(r, z),
    an array (2N, 2N) (columns [r; z]).  Returns a dict of grid fields.
    """
    N = B.N
    if with_jacobian:
        I = np.eye(N)
        Z0 = np.zeros((N, N))
        rr = Dual(r, np.hstack([I, Z0]))
        zz = Dual(z, np.hstack([Z0, I]))
        r1 = Dual(B.Ds[1] @ r, np.hstack([B.Ds[1], Z0]))
        r2 = Dual(B.Ds[2] @ r, np.hstack([B.Ds[2], Z0]))
        z1 = Dual(B.Dc[1] @ z, np.hstack([Z0, B.Dc[1]]))
        z2 = Dual(B.Dc[2] @ z, np.hstack([Z0, B.Dc[2]]))
    else:
        rr, zz = r, z
        r1, r2, z1, z2 = B.Ds[1] @ r, B.Ds[2] @ r, B.Dc[1] @ z, B.Dc[2] @ z
    g = _sqrt(r1 * r1 + z1 * z1)
    c_m = (r1 * z2 - z1 * r2) / (g * g * g)
    # divisions by r as (f / sin theta) / (r / sin theta), both on the coefficients
    rho = _apply(B.Vs, rr)
    if with_jacobian:
        zv = Dual(B.VsDc1 @ z, np.hstack([Z0, B.VsDc1]))
    else:
        zv = B.VsDc1 @ z
    c_phi = zv / (g * rho)
    H = -0.5 * (c_m + c_phi)
    K = c_m * c_phi
    Hs = _apply(B.Dc[1], H) / g
    Q = rr * Hs
    lap = _apply(B.VsDc1, Q) / (g * rho)
    gam_s = (B.Dc[1] @ gamma) / g
    j_n = -2.0 * gamma * H + 2.0 * lap + 4.0 * H * (H * H - K) + bond * (zz - zref)
    j_t = -gam_s
    n_r, n_z = z1 / g, -1.0 * r1 / g
    t_r, t_z = r1 / g, z1 / g
    Df_r = j_n * n_r + j_t * t_r
    Df_z = j_n * n_z + j_t * t_z
    out = {}
    if with_jacobian:
        out["jacobian"] = np.vstack([Df_r.d, Df_z.d])

        def val(x):
            return x.v if isinstance(x, Dual) else x
    else:
        def val(x):
            return x
    out.update(Df=np.concatenate([val(Df_r), val(Df_z)]), g=val(g), c_m=val(c_m),
               c_phi=val(c_phi), H=val(H), K=val(K), lap_H=val(lap), n_r=val(n_r),
               n_z=val(n_z), t_r=val(t_r), t_z=val(t_z), r1=val(r1), z1=val(z1))
    return out


def tension_operator(B, terms):
    """Matrix T (2N, N) with Df(gamma) - Df(0) = T gamma at fixed shape."""
    H, g = terms["H"], terms["g"]
    D = B.Dc[1]
    Tr = np.diag(-2.0 * H * terms["n_r"]) - (terms["t_r"] / g)[:, None] * D
    Tz = np.diag(-2.0 * H * terms["n_z"]) - (terms["t_z"] / g)[:, None] * D
    return np.vstack([Tr, Tz])


def divergence_operator(B, r, terms):
    """Matrix Div (N, 2N): div_s u = tau . u_theta / g + u_r / r at the grid nodes."""
    g = terms["g"]
    Dr = (terms["t_r"] / g)[:, None] * B.Ds[1] + np.diag(1.0 / r)
    Dz = (terms["t_z"] / g)[:, None] * B.Dc[1]
    return np.hstack([Dr, Dz])


def meridian(B, r, z):
    """The panel meridian (GL nodes) of grid values r, z."""
    P, n = B.P, B.n
    return Meridian(r=(B.Es0 @ r).reshape(P, n), z=(B.Ec0 @ z).reshape(P, n),
                    dr=(B.half * (B.Es1 @ r)).reshape(P, n),
                    dz=(B.half * (B.Ec1 @ z)).reshape(P, n))


def grid_single_layer(B, S_gl):
    """S_g (2N, 2N): grid velocity from grid traction, through the GL panels."""
    M = B.M
    left = np.vstack([B.ip_matrix_left(S_gl[:M]), B.ip_matrix_left(S_gl[M:])])  # (2N, 2M)
    return np.hstack([left[:, :M] @ B.Es0, left[:, M:] @ B.Ec0])


# ---------------------------------------------------------------------------- coefficients
def sin_coefficients(B, f):
    return B.A_sin @ f


def cos_coefficients(B, f):
    return B.A_cos @ f


def resolution_tail(B, r, z, H):
    """Relative size of the top quarter of the spectra of r, z and H (max of the three)."""
    N = B.N
    cut = int(0.75 * N)
    out = 0.0
    for c, scale in ((sin_coefficients(B, r), np.max(np.abs(r))),
                     (cos_coefficients(B, z), np.ptp(z)),
                     (cos_coefficients(B, H), max(np.max(np.abs(H)), 1.0))):
        out = max(out, float(np.max(np.abs(c[cut:])) / scale))
    return out


def spectral_filter(B, r, z, order=36, alpha=36.0):
    """Exponential filter exp(-alpha (k/N)^order) on the spectra of r and z.

    It removes the top ~10 % of the modes (factor 0.99 at k = 0.8 N, 0.4 at 0.9 N, 3e-3 at
    0.95 N) and leaves the resolved part of the spectrum alone: the standard cure for the
    slow growth of grid-scale modes fed by aliasing (products in the force, and the
    non-uniform resampling of the remeshing), which otherwise appears after ~1000 steps.
    """
    N = B.N
    fs = np.exp(-alpha * (B.k_sin / N) ** order)
    fc = np.exp(-alpha * (B.k_cos / N) ** order)
    return _synth_sin(B, fs * (B.A_sin @ r)), _synth_cos(B, fc * (B.A_cos @ z))


def _synth_sin(B, b):
    return np.sin(B._ang(B.k_sin)) @ b


def _synth_cos(B, a):
    return np.cos(B._ang(B.k_cos)) @ a


# ---------------------------------------------------------------------------- remeshing
def _cos_series_eval(a, t, p=0):
    k = np.arange(len(a), dtype=float)
    return (k ** p * np.cos(np.outer(t, k) + 0.5 * p * np.pi)) @ a


def _cos_primitive(a, t):
    """Int_0^t of the cosine series with coefficients a."""
    k = np.arange(1, len(a), dtype=float)
    return a[0] * t + np.sin(np.outer(t, k)) @ (a[1:] / k)


def monitor(B, terms, ell=0.3, smooth=0.125, wphi=0.2):
    r"""Mesh density per unit arclength, m = sqrt(1 + (ell c_m)^2 + (wphi ell c_phi)^2).

    The density combines the meridional curvature (necks, bulbs, poles) and, with a smaller
    weight, the circumferential curvature (a thin tether), then is smoothed in theta by a
    Gaussian filter exp(-(k / (smooth N))^2) on its cosine series (positive, even).
    Defaults chosen on the stationary state (Delta, Bo) = (0.93, 304): with N = 256 the
    velocity of its traction jump is a rigid translation to 1e-5 relative.
    """
    c_m, c_phi = terms["c_m"], terms["c_phi"]
    m = np.sqrt(1.0 + (ell * c_m) ** 2 + (wphi * ell * c_phi) ** 2)
    a = cos_coefficients(B, m)
    k = np.arange(B.N)
    a *= np.exp(-(k / (smooth * B.N)) ** 2)
    return a


def equidistribute(B, r, z, terms, N_new=None, ell=0.3, smooth=0.125, wphi=0.2):
    """New grid values (r, z) on N_new nodes equidistributing the monitor in theta.

    The new parameter beta has d(weighted arclength)/d beta uniform, weighted arclength
    density m(s) ds; the shape is the same curve (values of its interpolant), so this is
    pure reparametrisation: a tangential motion of the nodes.
    """
    N_new = B.N if N_new is None else N_new
    am = monitor(B, terms, ell=ell, smooth=smooth, wphi=wphi)
    mv = _cos_series_eval(am, B.theta)
    rho = mv * terms["g"]
    a = cos_coefficients(B, rho)
    a[np.arange(B.N) > 0.75 * B.N] = 0.0
    total = a[0] * np.pi
    target = total * (np.arange(N_new) + 0.5) / N_new
    # initial guess from a fine table, then Newton on Phi(theta) = target
    tf = np.linspace(0.0, np.pi, 8 * B.N + 1)
    Pf = _cos_primitive(a, tf)
    if np.any(np.diff(Pf) <= 0):
        raise ValueError("monitor density is not positive: the shape is under-resolved")
    t = np.interp(target, Pf, tf)
    for _ in range(30):
        f = _cos_primitive(a, t) - target
        d = _cos_series_eval(a, t)
        step = f / d
        t = np.clip(t - step, 0.0, np.pi)
        if np.max(np.abs(step)) < 1e-15:
            break
    r_new = B.eval_sin(t, 0) @ r
    z_new = B.eval_cos(t, 0) @ z
    return r_new, z_new


# ---------------------------------------------------------------------------- profiles
class SpectralProfile:
    """r, z, psi, gamma as functions of arclength s of a grid state (for tether.measure)."""

    def __init__(self, B, r, z, gamma):
        self.B = B
        self.bs = sin_coefficients(B, r)
        self.az = cos_coefficients(B, z)
        self.ag = cos_coefficients(B, gamma)
        r1, z1 = B.Ds[1] @ r, B.Dc[1] @ z
        self.ags = cos_coefficients(B, np.hypot(r1, z1))
        self.length = float(self.ags[0] * np.pi)
        tf = np.linspace(0.0, np.pi, 16 * B.N + 1)
        self._tf, self._sf = tf, _cos_primitive(self.ags, tf)

    def _sin(self, t, p=0):
        k = np.arange(1, len(self.bs) + 1, dtype=float)
        return (k ** p * np.sin(np.outer(t, k) + 0.5 * p * np.pi)) @ self.bs

    def theta_of_s(self, s):
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        t = np.interp(s, self._sf, self._tf)
        for _ in range(20):
            f = _cos_primitive(self.ags, t) - s
            d = _cos_series_eval(self.ags, t)
            step = f / d
            t = np.clip(t - step, 0.0, np.pi)
            if np.max(np.abs(step)) < 1e-15:
                break
        return t

    def r_theta(self, t):
        return self._sin(t)

    def z_theta(self, t):
        return _cos_series_eval(self.az, t)

    def fun(self, which):
        def f(s):
            scalar = np.ndim(s) == 0
            t = self.theta_of_s(s)
            if which == "r":
                v = self._sin(t)
            elif which == "z":
                v = _cos_series_eval(self.az, t)
            elif which == "gamma":
                v = _cos_series_eval(self.ag, t)
            else:
                v = np.arctan2(_cos_series_eval(self.az, t, 1), self._sin(t, 1))
                v = np.where(v < -0.5 * np.pi, v + 2 * np.pi, v)
            return float(v[0]) if scalar else v
        return f

    def c_m_rear(self):
        t = np.array([np.pi])
        r1, r2 = self._sin(t, 1), self._sin(t, 2)
        z1, z2 = _cos_series_eval(self.az, t, 1), _cos_series_eval(self.az, t, 2)
        g = np.hypot(r1, z1)
        return float(((r1 * z2 - z1 * r2) / g ** 3)[0])

    def samples(self, count=None):
        """(s, r, z, gamma) at the poles and at ``count`` points uniform in theta."""
        count = 4 * self.B.N if count is None else count
        t = np.linspace(0.0, np.pi, count + 1)
        s = _cos_primitive(self.ags, t)
        return (s, self._sin(t), _cos_series_eval(self.az, t),
                _cos_series_eval(self.ag, t))


def grid_from_curve(B, curve_r, curve_z, length):
    """Grid values of a curve given as functions of arclength (param theta = pi s / L)."""
    s = B.theta * length / np.pi
    return np.asarray(curve_r(s), dtype=float), np.asarray(curve_z(s), dtype=float)
