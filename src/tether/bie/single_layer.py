r"""Axisymmetric Stokes single-layer potential on a panelled meridian (numba).

Computes, for a traction-jump density Df = (Df_r, Df_z) given at the Gauss-Legendre nodes
of a :class:`~tether.surface.meridian.Meridian`, the velocity (docs/theory.md)

    u(x0) = -(1/(8 pi)) Int_S G(x0, x) . Df(x) dS(x)
          = -(1/(8 pi)) Int M(x0; x(s)) . Df(s) ds,

with M the ring kernel of :mod:`tether.bie.ring_kernel` (units: velocity kappa/(eta R0^2) for
Df in kappa/R0^3).  The density is the degree n-1 interpolant on each panel (Nystrom).

Quadrature, for a target x0 and a source panel of arclength h:

* far (distance >= eta(n) h): the panel's own n-point Gauss-Legendre rule, with eta(n)
  chosen so that its error is below 1e-16 for a point singularity that close
  (Bernstein ellipse rho = 10^(16/(2n)), eta = max(1, (rho - 1/rho)/4));
* near (target off the panel): the panel is split at the point u* closest to x0 into
  intervals whose lengths double away from u*, the first one as long as the distance d,
  each with a Gauss rule of NQ_MIN = 16 points or more (independent of the panel order,
  so low-order panels converge at their interpolation order) on the interpolated
  geometry and density.  Every interval
  is then at least its own length away from x0, so each rule converges geometrically
  (Bernstein-ellipse parameter >= 4);
* self (target on the panel, at u*): the same doubling intervals, but the two intervals
  touching u* integrate the logarithmic singularity exactly: the kernel is split as
  M = reg - ln(m1) lg (Cephes form of K and E), ln(m1) = ln((u-u*)^2) + smooth, and
  Int ln((u-u*)^2) g(u) du is done with the product weights of
  :func:`tether.bie.quadrature.log_endpoint_weights`.  Near the axis the first interval is
  shortened to ``C_AXIS`` r0 so that the smooth parts stay smooth (their scale is the
  distance 2 r0 to the mirror image of the target across the axis).

Targets on the axis (r0 = 0) use the exact m = 0 limit of the kernel (series branch).
"""
import numpy as np
from numba import prange

from .jit import jit
from .jit import pjit
from .quadrature import barycentric_weights, differentiation_matrix, gauss_legendre, \
    log_endpoint_weights
from .ring_kernel import ring_kernel, ring_kernel_split

NQ_MIN = 16     # points of the rule on the refined intervals of near and self panels
C_AXIS = 0.5    # first self interval no longer than C_AXIS * r0
MAX_LEVELS = 200
INV8PI = 1.0 / (8.0 * np.pi)


class Geometry:
    """Flat arrays of a meridian, as the numba kernels want them."""

    def __init__(self, mer):
        n = mer.n
        d = differentiation_matrix(n)
        x, w = gauss_legendre(n)
        self.n = n
        self.n_panels = mer.n_panels
        self.r = np.ascontiguousarray(mer.r)
        self.z = np.ascontiguousarray(mer.z)
        self.dr = np.ascontiguousarray(mer.dr)
        self.dz = np.ascontiguousarray(mer.dz)
        self.ddr = np.ascontiguousarray(mer.dr @ d.T)
        self.ddz = np.ascontiguousarray(mer.dz @ d.T)
        self.speed = np.ascontiguousarray(np.hypot(mer.dr, mer.dz))
        self.plen = np.ascontiguousarray((self.speed * w[None, :]).sum(axis=1))
        self.x = x
        self.w = w
        self.bw = barycentric_weights(n)
        nq = max(NQ_MIN, n)
        self.xq, self.wq = gauss_legendre(nq)
        self.wlogq = log_endpoint_weights(nq)
        self.eta_far = far_factor(n)

    def args(self):
        return (self.r, self.z, self.dr, self.dz, self.ddr, self.ddz, self.speed,
                self.plen, self.x, self.w, self.bw, self.xq, self.wq, self.wlogq,
                self.eta_far)


def far_factor(n, digits=16.0):
    """Distance, in panel lengths, beyond which the n-point panel rule is used as is."""
    rho = 10.0 ** (digits / (2.0 * n))
    return max(1.0, 0.25 * (rho - 1.0 / rho))


@jit
def _basis(u, x, bw, out):
    """Barycentric Lagrange basis on the nodes x at the point u (into out)."""
    n = x.shape[0]
    for j in range(n):
        if u == x[j]:
            for k in range(n):
                out[k] = 0.0
            out[j] = 1.0
            return
    s = 0.0
    for j in range(n):
        t = bw[j] / (u - x[j])
        out[j] = t
        s += t
    for j in range(n):
        out[j] /= s


@jit
def _interp(vals, basis):
    acc = 0.0
    for j in range(basis.shape[0]):
        acc += vals[j] * basis[j]
    return acc


@jit
def _closest_point(p, r0, z0, r, z, dr, dz, ddr, ddz, x, bw, basis):
    """Reference coordinate u* in [-1, 1] of the point of panel p closest to (r0, z0)."""
    n = x.shape[0]
    best_u = 0.0
    best_d2 = np.inf
    ns = 2 * n + 1
    for k in range(ns):
        u = -1.0 + 2.0 * k / (ns - 1)
        _basis(u, x, bw, basis)
        rr = _interp(r[p], basis) - r0
        zz = _interp(z[p], basis) - z0
        d2 = rr * rr + zz * zz
        if d2 < best_d2:
            best_d2 = d2
            best_u = u
    u = best_u
    for _ in range(8):
        _basis(u, x, bw, basis)
        rr = _interp(r[p], basis) - r0
        zz = _interp(z[p], basis) - z0
        ru = _interp(dr[p], basis)
        zu = _interp(dz[p], basis)
        g = rr * ru + zz * zu
        gp = ru * ru + zu * zu + rr * _interp(ddr[p], basis) + zz * _interp(ddz[p], basis)
        if gp <= 0.0:
            break
        step = g / gp
        un = min(1.0, max(-1.0, u - step))
        if abs(un - u) < 1e-15:
            u = un
            break
        u = un
    return u


@jit
def _add_interval(p, r0, z0, a, b, u_sing, logsplit, rr_row, rz_row, r, z, dr, dz,
                  x, bw, xq, wq, wlogq, basis, N):
    """Add Int_a^b M(x0; x(u)) L_j(u) |x_u| du to the two target rows.

    With ``logsplit`` the logarithm at u_sing (one end of [a, b]) is integrated exactly.
    """
    n = x.shape[0]
    half = 0.5 * (b - a)
    mid = 0.5 * (a + b)
    base = p * n
    if logsplit:
        length = abs(b - a)
        log_len = 2.0 * np.log(length)
    for k in range(xq.shape[0]):
        if logsplit:
            # v = -1 at the singular end
            if u_sing == a:
                u = a + length * 0.5 * (1.0 + xq[k])
            else:
                u = b - length * 0.5 * (1.0 + xq[k])
        else:
            u = mid + half * xq[k]
        _basis(u, x, bw, basis)
        rs = _interp(r[p], basis)
        zs = _interp(z[p], basis)
        sp = np.hypot(_interp(dr[p], basis), _interp(dz[p], basis))
        wt = wq[k] * abs(half) * sp
        if logsplit:
            reg, lg, rho2, delta2 = ring_kernel_split(r0, z0, rs, zs)
            du = u - u_sing
            ratio = ((rs - r0) / du) ** 2 + ((zs - z0) / du) ** 2
            smooth_log = np.log(ratio) - np.log(rho2)
            # M = reg - lg [ln((u-u*)^2) + smooth_log], ln((u-u*)^2) integrated exactly
            fac = smooth_log + log_len + 2.0 * wlogq[k] / wq[k]
            mzz = reg[0] - lg[0] * fac
            mzr = reg[1] - lg[1] * fac
            mrz = reg[2] - lg[2] * fac
            mrr = reg[3] - lg[3] * fac
        else:
            mzz, mzr, mrz, mrr = ring_kernel(r0, z0, rs, zs)
        for j in range(n):
            c = wt * basis[j]
            if c == 0.0:
                continue
            col = base + j
            rr_row[col] += mrr * c
            rr_row[N + col] += mrz * c
            rz_row[col] += mzr * c
            rz_row[N + col] += mzz * c


@jit
def _add_graded(p, r0, z0, u_star, first, logsplit, rr_row, rz_row, r, z, dr, dz,
                x, bw, xq, wq, wlogq, basis, N):
    """Intervals doubling in length away from u_star on both sides, the first of length
    ``first`` (reference units)."""
    for side in (1.0, -1.0):
        end = 1.0 if side > 0 else -1.0
        span = abs(end - u_star)
        if span <= 0.0:
            continue
        lo = 0.0
        hi = min(first, span)
        level = 0
        while level < MAX_LEVELS:
            if span - hi < 0.25 * (hi - lo):
                hi = span  # do not leave a sliver at the panel end
            if side > 0:
                a = u_star + lo
                b = u_star + hi
            else:
                a = u_star - hi
                b = u_star - lo
            _add_interval(p, r0, z0, a, b, u_star, logsplit and level == 0, rr_row, rz_row,
                          r, z, dr, dz, x, bw, xq, wq, wlogq, basis, N)
            if hi >= span:
                break
            # the next interval is as long as its distance to u_star
            lo = hi
            hi = min(2.0 * hi, span)
            level += 1


@jit
def _add_source_panel(p, r0, z0, self_panel, u_self, rr_row, rz_row, r, z, dr, dz, ddr,
                      ddz, speed, plen, x, w, bw, xq, wq, wlogq, eta_far, basis):
    """Add the contribution of source panel p to the two rows of the target (r0, z0)
    (unscaled: without the -1/(8 pi) prefactor)."""
    n = x.shape[0]
    N = r.shape[0] * n
    base = p * n
    if p == self_panel:
        _basis(u_self, x, bw, basis)
        sp = np.hypot(_interp(dr[p], basis), _interp(dz[p], basis))
        first = 2.0
        if r0 > 0.0:
            first = min(first, C_AXIS * r0 / sp)
        _add_graded(p, r0, z0, u_self, first, True, rr_row, rz_row, r, z, dr, dz,
                    x, bw, xq, wq, wlogq, basis, N)
        return
    dmin2 = np.inf
    for j in range(n):
        d2 = (r[p, j] - r0) ** 2 + (z[p, j] - z0) ** 2
        if d2 < dmin2:
            dmin2 = d2
    h = plen[p]
    if dmin2 >= (eta_far * h) ** 2:
        for j in range(n):
            mzz, mzr, mrz, mrr = ring_kernel(r0, z0, r[p, j], z[p, j])
            c = w[j] * speed[p, j]
            col = base + j
            rr_row[col] += mrr * c
            rr_row[N + col] += mrz * c
            rz_row[col] += mzr * c
            rz_row[N + col] += mzz * c
        return
    u_star = _closest_point(p, r0, z0, r, z, dr, dz, ddr, ddz, x, bw, basis)
    _basis(u_star, x, bw, basis)
    rs = _interp(r[p], basis)
    zs = _interp(z[p], basis)
    sp = np.hypot(_interp(dr[p], basis), _interp(dz[p], basis))
    dist = np.hypot(rs - r0, zs - z0)
    if dist <= 1e-13 * h:
        # the target lies on this panel although it is not one of its nodes
        first = 2.0
        if r0 > 0.0:
            first = min(first, C_AXIS * r0 / sp)
        _add_graded(p, rs, zs, u_star, first, True, rr_row, rz_row, r, z, dr, dz,
                    x, bw, xq, wq, wlogq, basis, N)
    else:
        _add_graded(p, r0, z0, u_star, dist / sp, False, rr_row, rz_row, r, z, dr, dz,
                    x, bw, xq, wq, wlogq, basis, N)


@jit
def target_rows(r0, z0, self_panel, u_self, rr_row, rz_row, r, z, dr, dz, ddr, ddz,
                speed, plen, x, w, bw, xq, wq, wlogq, eta_far):
    """Fill the velocity rows (u_r, u_z) at the target (r0, z0) against all node values.

    ``self_panel`` >= 0 says that the target lies on that panel at reference coordinate
    ``u_self``; otherwise pass -1.  Rows must be zeroed by the caller; the -1/(8 pi)
    prefactor is applied here.
    """
    n_panels, n = r.shape
    N = n_panels * n
    basis = np.empty(n)
    for p in range(n_panels):
        _add_source_panel(p, r0, z0, self_panel, u_self, rr_row, rz_row, r, z, dr, dz,
                          ddr, ddz, speed, plen, x, w, bw, xq, wq, wlogq, eta_far, basis)
    for k in range(2 * N):
        rr_row[k] *= -INV8PI
        rz_row[k] *= -INV8PI


@pjit
def _assemble_panel(S, q, r, z, dr, dz, ddr, ddz, speed, plen, x, w, bw, xq, wq, wlogq,
                    eta_far):
    """The columns of source panel q for every node target (the rest of S untouched)."""
    n_panels, n = r.shape
    N = n_panels * n
    for i in prange(N):
        p = i // n
        j = i % n
        rr_row = np.zeros(2 * N)
        rz_row = np.zeros(2 * N)
        basis = np.empty(n)
        _add_source_panel(q, r[p, j], z[p, j], p, x[j], rr_row, rz_row, r, z, dr, dz,
                          ddr, ddz, speed, plen, x, w, bw, xq, wq, wlogq, eta_far, basis)
        for k in range(n):
            S[i, q * n + k] = -INV8PI * rr_row[q * n + k]
            S[i, N + q * n + k] = -INV8PI * rr_row[N + q * n + k]
            S[N + i, q * n + k] = -INV8PI * rz_row[q * n + k]
            S[N + i, N + q * n + k] = -INV8PI * rz_row[N + q * n + k]


@pjit
def _assemble(S, r, z, dr, dz, ddr, ddz, speed, plen, x, w, bw, xq, wq, wlogq, eta_far):
    n_panels, n = r.shape
    N = n_panels * n
    for i in prange(N):
        p = i // n
        j = i % n
        S[i, :] = 0.0
        S[N + i, :] = 0.0
        target_rows(r[p, j], z[p, j], p, x[j], S[i], S[N + i], r, z, dr, dz, ddr, ddz,
                    speed, plen, x, w, bw, xq, wq, wlogq, eta_far)


@pjit
def _evaluate(points_r, points_z, density, out, r, z, dr, dz, ddr, ddz, speed, plen,
              x, w, bw, xq, wq, wlogq, eta_far):
    N = r.size
    for i in prange(points_r.shape[0]):
        rr_row = np.zeros(2 * N)
        rz_row = np.zeros(2 * N)
        target_rows(points_r[i], points_z[i], -1, 0.0, rr_row, rz_row, r, z, dr, dz,
                    ddr, ddz, speed, plen, x, w, bw, xq, wq, wlogq, eta_far)
        ur = 0.0
        uz = 0.0
        for k in range(2 * N):
            ur += rr_row[k] * density[k]
            uz += rz_row[k] * density[k]
        out[i, 0] = ur
        out[i, 1] = uz


def single_layer_matrix(mer):
    """The matrix S with u = S Df at the nodes.

    Unknown ordering: [Df_r at all nodes (panel order), Df_z at all nodes]; the velocity
    has the same ordering [u_r, u_z].
    """
    geo = Geometry(mer)
    N = mer.n_nodes
    S = np.empty((2 * N, 2 * N))
    _assemble(S, *geo.args())
    return S


def single_layer_panel_columns(mer, panel, out=None):
    """The columns of S for the density on one source panel: (2N, 2n), columns [Df_r at
    the panel's nodes, Df_z at them], rows [u_r; u_z] at all nodes (the geometric
    derivative of S along a node of that panel changes only these columns and the node's
    own rows)."""
    geo = Geometry(mer)
    N, n = mer.n_nodes, mer.n
    S = np.zeros((2 * N, 2 * N)) if out is None else out
    _assemble_panel(S, int(panel), *geo.args())
    cols = np.concatenate([np.arange(panel * n, (panel + 1) * n),
                           N + np.arange(panel * n, (panel + 1) * n)])
    return S[:, cols]


def single_layer_rows(mer, node, position=None):
    """The two rows (u_r, u_z) of S at the target node ``node`` (flat index), or with the
    target moved to ``position`` = (r0, z0) on the same panel: (2, 2N)."""
    geo = Geometry(mer)
    n = mer.n
    N = mer.n_nodes
    p, j = divmod(int(node), n)
    r0, z0 = (mer.r.ravel()[node], mer.z.ravel()[node]) if position is None else position
    rows = np.zeros((2, 2 * N))
    target_rows(float(r0), float(z0), p, geo.x[j], rows[0], rows[1], *geo.args())
    return rows


def single_layer_velocity(mer, density, points):
    """Velocity (u_r, u_z) at arbitrary points (shape (k, 2), columns r, z) off or on S.

    ``density`` is [Df_r; Df_z] at the nodes (length 2 N).  Points are treated as generic
    targets: one exactly on the surface but not at a node is detected and handled with the
    singular quadrature.
    """
    geo = Geometry(mer)
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if pts.shape[1] != 2:
        raise ValueError("points must have shape (k, 2): columns r, z")
    if not np.all(np.isfinite(pts)):
        raise ValueError("points contain NaN or infinite values")
    if np.any(pts[:, 0] < 0):
        raise ValueError("points must have r >= 0")
    density = np.ascontiguousarray(density, dtype=float)
    if density.shape != (2 * mer.n_nodes,):
        raise ValueError(f"density must have length 2 N = {2 * mer.n_nodes}")
    out = np.empty((len(pts), 2))
    _evaluate(np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1]), density,
              out, *geo.args())
    return out
