r"""The stationary shape equations of a settling vesicle as a first-order system.

docs/theory.md: in the stationary state the membrane translates rigidly with velocity
U e_z and the traction jump equals Df = U t_rig + c n, t_rig the rigid-body traction of the
shape (unit velocity).  With Df = -f_m + Bo z n and
f_m = {2 gamma H - [2 Lap_s H + 4 H (H^2 - K)]} n + grad_s gamma, the two components are

    tangential:  -d gamma/ds = U t_tau,
    normal:      -2 gamma H + 2 Lap_s H + 4 H (H^2 - K) + Bo z = U t_n + c,

t_tau = t_rig . tau, t_n = t_rig . n.  In the normalised arclength sigma = s / L (L the total
meridian length, an unknown) the state y = (r, z, psi, H, Q, gamma, a, v), Q = r dH/ds,
a and v the area and volume swept from the front pole, obeys y' = L G(y):

    r' = cos psi,   z' = sin psi,   psi' = c_m = -2 H - sin(psi)/r,   H' = Q / r,
    Q' = r Lap_s H = (r/2) [U t_n + c + 2 gamma H - 4 H (H^2 - K) - Bo z],  K = c_m sin(psi)/r,
    gamma' = -U t_tau,   a' = 2 pi r,   v' = pi r^2 sin psi.

Parameters p = (L, U, c).  Boundary conditions (11 = 8 + 3): at the front pole sigma = 0,
r = z = psi = Q = a = v = 0; at the rear pole sigma = 1, r = 0, psi = pi, Q = 0, a = A, v = V.
Regularity at the rear pole fixes U: the force balance U = -Bo V / D is not imposed but
comes out (and is checked independently against the boundary-integral drag D).
"""
import numpy as np

R, Z, PSI, H, Q, GAMMA, AREA, VOL = range(8)
N_COMP = 8
P_LEN, P_U, P_C = range(3)
N_PARAM = 3
COMPONENTS = ("r", "z", "psi", "H", "Q", "gamma", "area", "volume")


def rhs(y, t_n, t_tau, params, bond):
    """G(y) at nodes: y (..., 8), t_n and t_tau (...), params (L, U, c). Returns L G."""
    L, U, c = params[P_LEN], params[P_U], params[P_C]
    r, z, psi, Hm, Qv, gam = (y[..., i] for i in range(6))
    sp_ = np.sin(psi)
    cphi = sp_ / r
    cm = -2.0 * Hm - cphi
    K = cm * cphi
    lap = 0.5 * (U * t_n + c + 2.0 * gam * Hm - 4.0 * Hm * (Hm * Hm - K) - bond * z)
    g = np.empty(y.shape, dtype=np.result_type(y, t_n, params))
    g[..., R] = np.cos(psi)
    g[..., Z] = sp_
    g[..., PSI] = cm
    g[..., H] = Qv / r
    g[..., Q] = r * lap
    g[..., GAMMA] = -U * t_tau
    g[..., AREA] = 2.0 * np.pi * r
    g[..., VOL] = np.pi * r * r * sp_
    return L * g


def rhs_and_jacobians(y, t_n, t_tau, params, bond, step=1e-30):
    """L G, dG/dy (..., 8, 8) and dG/dp (..., 8, 3) by complex-step differentiation."""
    f = rhs(y, t_n, t_tau, params, bond)
    jy = np.empty(y.shape + (N_COMP,))
    for b in range(N_COMP):
        yc = y.astype(complex)
        yc[..., b] += 1j * step
        jy[..., :, b] = rhs(yc, t_n, t_tau, params, bond).imag / step
    jp = np.empty(y.shape + (N_PARAM,))
    for b in range(N_PARAM):
        pc = np.asarray(params, dtype=complex).copy()
        pc[b] += 1j * step
        jp[..., :, b] = rhs(y, t_n, t_tau, pc, bond).imag / step
    return f, jy, jp


def boundary_conditions(ends, area, volume):
    """The 11 boundary residuals from the end values ends[0] (front) and ends[-1] (rear)."""
    a, b = ends[0], ends[-1]
    return np.array([a[R], a[Z], a[PSI], a[Q], a[AREA], a[VOL],
                     b[R], b[PSI] - np.pi, b[Q], b[AREA] - area, b[VOL] - volume])


def boundary_jacobian_entries():
    """(row, end, component, value) of the boundary conditions' derivatives."""
    front = [(0, R), (1, Z), (2, PSI), (3, Q), (4, AREA), (5, VOL)]
    rear = [(6, R), (7, PSI), (8, Q), (9, AREA), (10, VOL)]
    return [(row, 0, comp, 1.0) for row, comp in front] + \
           [(row, -1, comp, 1.0) for row, comp in rear]
