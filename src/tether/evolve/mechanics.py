r"""The membrane mechanics on the Fourier grid: traction jump, tension and divergence
operators, the single layer through the Gauss-Legendre panels.

At the grid nodes (docs/theory.md; signs as in :mod:`tether.surface.membrane`):

    g = |x_theta|,  tau = (r_theta, z_theta)/g,  n = (z_theta, -r_theta)/g,
    c_m = (r_theta z_thth - z_theta r_thth)/g^3,  c_phi = z_theta/(g r),
    H = -(c_m + c_phi)/2,  K = c_m c_phi,  dH/ds = H_theta/g,
    Lap_s H = (r dH/ds)_theta / (g r),
    Df = j_n n + j_t tau,  j_n = -2 gamma H + 2 Lap_s H + 4 H (H^2 - K) + Bo (z - z_ref),
    j_t = -d gamma/ds,
    div_s u = tau . u_theta / g + u_r / r.

(z_ref: any constant -- Bo z_ref n carries no velocity on a closed surface; the centroid is
used.)  Units: docs/theory.md (R0, kappa, eta).

:func:`kernel_derivative` is the geometric derivative of the single layer on this grid,
K = d(S_g(r, z) Df)/d(r, z) at fixed traction Df: the part of the velocity's Jacobian the
time stepper's W-method neglects (it freezes the kernel).
"""
import numpy as np

from ..bie.single_layer import single_layer_matrix
from ..surface.meridian import Meridian
from .dual import Dual, apply, sqrt


def shape_terms(B, r, z, gamma, bond, zref, with_jacobian=False, shift=0.0):
    """Traction jump Df = (Df_r, Df_z) on the grid and, optionally, its Jacobian.

    ``gamma`` is held fixed; ``shift`` is a uniform normal traction c n added to Df (like
    -Bo z_ref it drives no flow in the continuum; the frame's pressure gauge sets it).  With
    ``with_jacobian`` the result carries d Df / d(r, z) at fixed gamma and shift, an array
    (2N, 2N) (columns [r; z]).  Returns a dict of grid fields.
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
    g = sqrt(r1 * r1 + z1 * z1)
    c_m = (r1 * z2 - z1 * r2) / (g * g * g)
    # divisions by r as (f / sin theta) / (r / sin theta), both on the coefficients
    rho = apply(B.Vs, rr)
    if with_jacobian:
        zv = Dual(B.VsDc1 @ z, np.hstack([Z0, B.VsDc1]))
    else:
        zv = B.VsDc1 @ z
    c_phi = zv / (g * rho)
    H = -0.5 * (c_m + c_phi)
    K = c_m * c_phi
    Hs = apply(B.Dc[1], H) / g
    Q = rr * Hs
    lap = apply(B.VsDc1, Q) / (g * rho)
    gam_s = (B.Dc[1] @ gamma) / g
    j_n = -2.0 * gamma * H + 2.0 * lap + 4.0 * H * (H * H - K) + bond * (zz - zref) + shift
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


def divergence_shape_derivative(B, r, z, u):
    """D_u = d(Div(X) u)/dX (N, 2N) at fixed grid velocity u, analytic.

    Div(X) u = (r_th / g^2) (u_r)_th + u_r / r + (z_th / g^2) (u_z)_th
    (:func:`divergence_operator`)."""
    N = B.N
    r1, z1 = B.Ds[1] @ r, B.Dc[1] @ z
    g2 = r1 * r1 + z1 * z1
    p, q = B.Ds[1] @ u[:N], B.Dc[1] @ u[N:]
    s = (r1 * p + z1 * q) / (g2 * g2)
    c_r1 = p / g2 - 2.0 * r1 * s
    c_z1 = q / g2 - 2.0 * z1 * s
    Dr = c_r1[:, None] * B.Ds[1] + np.diag(-u[:N] / (r * r))
    Dz = c_z1[:, None] * B.Dc[1]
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


def grid_velocity(B, r, z, Df):
    """S_g(r, z) Df: the grid velocity of the fixed grid traction Df on the shape (r, z);
    Df (2N,) or several tractions as the columns of (2N, m).

    Applied as products with vectors (traction to the GL nodes, single layer, back to the
    grid), not through the matrix S_g of :func:`grid_single_layer`: forming S_g costs
    O(N^3) against the assembly's O(N^2), and :func:`kernel_derivative` needs one velocity
    per direction (BENCHMARKS.md section 7, "The cost of a spectrum")."""
    M, N = B.M, B.N
    Df = np.asarray(Df)
    cols = Df.reshape(2 * N, -1)
    traction_gl = np.concatenate([B.Es0 @ cols[:N], B.Ec0 @ cols[N:]])
    u_gl = single_layer_matrix(meridian(B, r, z)) @ traction_gl
    u = np.empty_like(cols)
    for j in range(cols.shape[1]):
        u[:N, j] = B.grid_from_gl(u_gl[:M, j])
        u[N:, j] = B.grid_from_gl(u_gl[M:, j])
    return u.reshape(Df.shape)


def kernel_derivative(B, r, z, Df, eps=1e-7, directions=None):
    """K = d(S_g(r, z) Df)/d(r, z) at fixed grid traction Df: (2N, 2N), columns [r; z];
    with ``directions`` (2N, m) the product K D instead (m assemblies, not 2N).  With
    several tractions, Df (2N, p), the result has a last axis of length p (one assembly
    per column serves them all).

    One-sided differences with step ``eps`` (relative to the largest entry of a direction;
    one single-layer assembly per column): the single layer is smooth in the node
    positions, so they are accurate to ~eps relative.
    """
    N = B.N
    X0 = np.concatenate([r, z])
    u0 = grid_velocity(B, r, z, Df)
    D = np.eye(2 * N) if directions is None else directions
    KD = np.empty((2 * N, D.shape[1]) + np.shape(Df)[1:])
    for j in range(D.shape[1]):
        d = D[:, j]
        step = eps / max(np.max(np.abs(d)), 1e-300)
        X = X0 + step * d
        KD[:, j] = (grid_velocity(B, X[:N], X[N:], Df) - u0) / step
    return KD


def normal_rotation(B, r, z):
    """R (N, 2N): dn = tau (R dX), the normal turning with the tangent,
    R dX = (r_th dz_th - z_th dr_th) / g^2."""
    r1, z1 = B.Ds[1] @ r, B.Dc[1] @ z
    g2 = r1 * r1 + z1 * z1
    return np.hstack([-(z1 / g2)[:, None] * B.Ds[1], (r1 / g2)[:, None] * B.Dc[1]])


def normal_derivative(B, r, z):
    """(dn_r/dX, dn_z/dX), each (N, 2N): dn = ((r_th dz_th - z_th dr_th) / g^2) tau."""
    r1, z1 = B.Ds[1] @ r, B.Dc[1] @ z
    g = np.sqrt(r1 * r1 + z1 * z1)
    rot = normal_rotation(B, r, z)
    return (r1 / g)[:, None] * rot, (z1 / g)[:, None] * rot
