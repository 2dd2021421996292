r"""The shape equations of a moving vesicle as a first-order system on the meridian.

The stationary system of :mod:`tether.steady.shape_equation` holds at every instant once
the rigid traction U t_rig is replaced by the traction jump of the actual membrane velocity
(docs/dynamics.md, "The panel stepper").  In the frame that moves with the front pole at
velocity U e_z the membrane velocity is u = U e_z + w, with w = w_n n + w_tau tau the
co-moving velocity, and

    Df = t + c n,    S[t] = u on S,    (W n)^T t = 0,

t the traction of the velocity u by the deflated first-kind solve of
:class:`tether.bie.rigid.ResistanceOperator` (t = U t_rig when w = 0) and c the pressure
constant that S cannot see.  With Df = -f_m + Bo z n the force balance reads, component by
component, as in the stationary case:

    tangential:  -d gamma/ds = t . tau,
    normal:      -2 gamma H + 2 Lap_s H + 4 H (H^2 - K) + Bo z = t . n + c,

so bending and the tension's 2 gamma H term stay local and never pass through S.  The
inextensibility of the membrane, div_s u = (1/r) d(r w_tau)/ds - 2 H w_n = 0, becomes one
more component, the membrane flux F = r w_tau:

    F' = L r (2 H w_n + alpha),      F = 0 at both poles,

alpha a uniform multiplier (the discrete kinematics conserve the area only up to the time
discretisation, while A is imposed exactly; alpha = 0 in the continuum and in a
stationary state).  The normal velocity w_n comes from the kinematics (the caller's time
discretisation: :mod:`tether.dynamics.step`).

Unknowns: the 8 components of the stationary system plus F; parameters (L, U, c, alpha).
Boundary conditions (13 = 9 + 4): those of the stationary system and F = 0 at both poles.
As w -> 0 (a stationary state) F = 0, alpha = 0, t = U t_rig and the system is the
stationary one.
"""
import numpy as np

from ..steady import shape_equation as se

R, Z, PSI, H, Q, GAMMA, AREA, VOL = range(8)
FLUX = 8
N_COMP = 9
P_LEN, P_U, P_C, P_ALPHA = range(4)
N_PARAM = 4
COMPONENTS = se.COMPONENTS + ("flux",)
PARAMETERS = ("length", "velocity", "pressure", "dilation")


def rhs(y, t_r, t_z, w_n, params, bond):
    """L G(y) at nodes: y (..., 9), the traction (t_r, t_z) and the normal velocity w_n
    (...), params (L, U, c, alpha).  U does not enter G: it is carried by t."""
    L, c, alpha = params[P_LEN], params[P_C], params[P_ALPHA]
    psi = y[..., PSI]
    s, co = np.sin(psi), np.cos(psi)
    t_n = t_r * s - t_z * co
    t_tau = t_r * co + t_z * s
    steady_params = np.array([L, 1.0, c], dtype=np.result_type(params, float))
    g = np.empty(y.shape, dtype=np.result_type(y, t_r, t_z, w_n, params))
    g[..., :FLUX] = se.rhs(y[..., :FLUX], t_n, t_tau, steady_params, bond)
    g[..., FLUX] = L * y[..., R] * (2.0 * y[..., H] * w_n + alpha)
    return g


def rhs_jacobians(y, t_r, t_z, w_n, params, bond, step=1e-30):
    """L G and its derivatives by complex steps: dG/dy (..., 9, 9), dG/dt (..., 9, 2)
    (columns t_r, t_z), dG/dw_n (..., 9) and dG/dp (..., 9, 4)."""
    f = rhs(y, t_r, t_z, w_n, params, bond)
    jy = np.empty(y.shape + (N_COMP,))
    for b in range(N_COMP):
        yc = y.astype(complex)
        yc[..., b] += 1j * step
        jy[..., :, b] = rhs(yc, t_r, t_z, w_n, params, bond).imag / step
    jt = np.empty(y.shape + (2,))
    jt[..., 0] = rhs(y, t_r + 1j * step, t_z, w_n, params, bond).imag / step
    jt[..., 1] = rhs(y, t_r, t_z + 1j * step, w_n, params, bond).imag / step
    jw = rhs(y, t_r, t_z, w_n + 1j * step, params, bond).imag / step
    jp = np.empty(y.shape + (N_PARAM,))
    for b in range(N_PARAM):
        pc = np.asarray(params, dtype=complex).copy()
        pc[b] += 1j * step
        jp[..., :, b] = rhs(y, t_r, t_z, w_n, pc, bond).imag / step
    return f, jy, jt, jw, jp


def boundary_conditions(ends, area, volume):
    """The 13 boundary residuals: the stationary system's 11 and F = 0 at both poles."""
    return np.concatenate([se.boundary_conditions(ends[:, :FLUX], area, volume),
                           [ends[0, FLUX], ends[-1, FLUX]]])


def boundary_jacobian_entries():
    """(row, end, component, value) of the boundary conditions' derivatives."""
    n = len(se.boundary_jacobian_entries())
    return se.boundary_jacobian_entries() + [(n, 0, FLUX, 1.0), (n + 1, -1, FLUX, 1.0)]


def membrane_velocity(psi, flux, r, w_n, U):
    """(u_r, u_z) of u = U e_z + w_n n + (F / r) tau at nodes (n = (sin psi, -cos psi),
    tau = (cos psi, sin psi))."""
    s, co = np.sin(psi), np.cos(psi)
    w_tau = flux / r
    return w_n * s + w_tau * co, U - w_n * co + w_tau * s
