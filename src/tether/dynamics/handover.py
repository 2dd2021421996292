r"""Initial states of the panel stepper: a shape given as functions of arclength, put on an
adapted collocation mesh.

Only the shape (r, z) is a state of the dynamics; psi, H, Q are its exact derivatives and
the tension, the membrane flux and the parameters are what the first step's Newton
solves for (given here as its starting guess).  Two sources:

* the prolate spheroid with the vesicle's area and volume (:func:`from_spheroid`);
* a state of the Fourier-grid stepper (:func:`from_evolve_grid`: its trigonometric
  interpolants evaluated at the collocation nodes, psi, H and Q from their exact theta
  derivatives, the tension from its series).
"""
import numpy as np
from scipy.special import ellipeinc

from .. import scene
from ..bie.quadrature import gauss_legendre
from ..steady import shape_equation as se
from ..steady.collocation import Mesh, integration_matrix
from ..steady.mesh import adapted_breaks
from ..steady.seeds import prolate_axes
from . import equations as eq
from .step import layout


def mesh_state(values, length, settings, initial_panels=8, max_rounds=24):
    """(mesh, ends, nodes) of the 9 components on a mesh adapted to ``values`` (a callable
    sigma -> (..., 6) values of the components r, z, psi, H, Q, gamma;
    the swept area and volume are recomputed here by the collocation quadrature, the
    membrane flux set to 0).  The mesh follows the shape (psi, H): the tension is only the
    first Newton's guess, and a tension taken from another discretisation carries that
    discretisation's noise."""
    breaks = np.linspace(0.0, 1.0, initial_panels + 1)
    for _ in range(max_rounds):
        mesh, ends, nodes = _build(values, length, Mesh(breaks, settings.n))
        shape_only = nodes.copy()
        shape_only[..., eq.GAMMA] = 0.0
        new = adapted_breaks(mesh, shape_only, settings)
        if new is None:
            return mesh, ends, nodes
        if len(new) - 1 > settings.max_panels:
            raise ValueError(f"the initial shape needs more than max_panels="
                             f"{settings.max_panels} panels at mesh_tol={settings.mesh_tol:g}")
        breaks = new
    raise ValueError("mesh adaptation of the initial shape does not settle")


def _build(values, length, mesh):
    nodes = np.zeros(mesh.nodes.shape + (eq.N_COMP,))
    ends = np.zeros((mesh.n_panels + 1, eq.N_COMP))
    nodes[..., :eq.AREA] = values(mesh.nodes)
    ends[:, :eq.AREA] = values(mesh.breaks)
    complete_components(mesh, ends, nodes, length)
    return mesh, ends, nodes


def complete_components(mesh, ends, nodes, length):
    """Given r, z, psi, H, Q, gamma at the ``nodes`` and panel ``ends`` of ``mesh`` (a
    meridian of arclength ``length``): put the front pole at z = 0, set the poles' values
    (r, Q = 0, psi = 0 and pi, z = 0 at the front, H interpolated) and fill the swept
    area and volume by the collocation quadrature, in place."""
    n = mesh.n
    z0 = ends[0, eq.Z]
    nodes[..., eq.Z] -= z0
    ends[:, eq.Z] -= z0
    ends[0, [eq.R, eq.Z, eq.PSI, eq.Q]] = 0.0
    ends[-1, [eq.R, eq.Q]] = 0.0
    ends[-1, eq.PSI] = np.pi
    H_poles = mesh.interpolate(nodes[..., [eq.H]], np.array([0.0, 1.0]))
    ends[0, eq.H], ends[-1, eq.H] = H_poles[0, 0], H_poles[1, 0]
    A = integration_matrix(n)
    _, w = gauss_legendre(n)
    r, psi = nodes[..., eq.R], nodes[..., eq.PSI]
    for comp, f in ((eq.AREA, length * 2 * np.pi * r),
                    (eq.VOL, length * np.pi * r ** 2 * np.sin(psi))):
        acc = 0.0
        for k in range(mesh.n_panels):
            h = mesh.h[k]
            nodes[k, :, comp] = acc + 0.5 * h * A @ f[k]
            ends[k, comp] = acc
            acc += 0.5 * h * w @ f[k]
        ends[-1, comp] = acc


def initial_unknowns(mesh, ends, nodes, length, velocity=0.0, pressure=0.0):
    return layout(mesh).join(ends, nodes, np.array([length, velocity, pressure, 0.0]))


class Spheroid:
    """The spheroid r = b sin(theta), z = a (1 - cos theta) (a along the axis) as exact
    functions of sigma = s / L: s(theta) = b E(theta | 1 - a^2/b^2) (the incomplete
    elliptic integral of the second kind), inverted by Newton; the curvatures in closed
    form, Q = r dH/ds by a complex step in theta."""

    def __init__(self, a, b):
        self.a, self.b = float(a), float(b)
        self.m = 1.0 - (self.a / self.b) ** 2
        self.length = self._s(np.array([np.pi]))[0]

    def _s(self, theta):
        return self.b * ellipeinc(theta, self.m)

    def _speed(self, theta):
        return np.sqrt((self.a * np.sin(theta)) ** 2 + (self.b * np.cos(theta)) ** 2)

    def theta_of_s(self, s):
        th = np.pi * s / self.length
        for _ in range(50):
            step = (self._s(th) - s) / self._speed(th)
            th = np.clip(th - step, 0.0, np.pi)
            if np.max(np.abs(step)) < 1e-15:
                break
        return th

    def _H(self, th):
        a, b = self.a, self.b
        c_m = a * b / ((a * np.sin(th)) ** 2 + (b * np.cos(th)) ** 2) ** 1.5
        # c_phi = sin(psi) / r = (a sin th / g) / (b sin th) = a / (b g)
        c_phi = a / (b * self._speed(th))
        return -0.5 * (c_m + c_phi)

    def values(self, sigma):
        th = self.theta_of_s(np.asarray(sigma, dtype=float).ravel() * self.length)
        a, b = self.a, self.b
        y = np.zeros(th.shape + (6,))
        y[:, se.R] = b * np.sin(th)
        y[:, se.Z] = a * (1.0 - np.cos(th))
        y[:, se.PSI] = np.arctan2(a * np.sin(th), b * np.cos(th)) % (2 * np.pi)
        y[:, se.PSI] = np.where(th >= np.pi, np.pi, y[:, se.PSI])
        y[:, se.H] = self._H(th)
        dH = np.imag(self._H(th + 1e-30j)) / 1e-30
        y[:, se.Q] = y[:, se.R] * dH / self._speed(th)
        return y.reshape(np.shape(sigma) + (6,))


def from_spheroid(delta, settings):
    """(mesh, X) of the prolate spheroid with area 4 pi + delta and volume 4 pi / 3."""
    scene.check_case(delta, 0.0)
    a, b = prolate_axes(scene.area(delta))
    shape = Spheroid(a, b)
    mesh, ends, nodes = mesh_state(shape.values, shape.length, settings)
    return mesh, initial_unknowns(mesh, ends, nodes, shape.length)


class GridShape:
    """A Fourier-grid shape (r, z, gamma on the grid of :mod:`tether.evolve.spectral`) as
    exact functions of sigma = s / L."""

    def __init__(self, B, r, z, gamma):
        from ..evolve.profiles import SpectralProfile
        self.prof = SpectralProfile(B, r, z, gamma)
        self.length = self.prof.length

    def values(self, sigma):
        p = self.prof
        t = p.theta_of_s(np.asarray(sigma).ravel() * self.length)
        r = [p.r_theta(t, k) for k in range(4)]
        z = [p.z_theta(t, k) for k in range(4)]
        g = np.hypot(r[1], z[1])
        psi = np.arctan2(z[1], r[1])
        psi = np.where(psi < -0.5 * np.pi, psi + 2 * np.pi, psi)
        num = r[1] * z[2] - z[1] * r[2]
        dg = (r[1] * r[2] + z[1] * z[2]) / g
        c_m = num / g ** 3
        dc_m = ((r[1] * z[3] - z[1] * r[3]) / g ** 3 - 3 * num * dg / g ** 4) / g
        with np.errstate(invalid="ignore", divide="ignore"):
            c_phi = z[1] / (g * r[0])
            dc_phi = (z[2] / (g * r[0]) - z[1] * dg / (g ** 2 * r[0])
                      - z[1] * r[1] / (g * r[0] ** 2)) / g
        y = np.zeros(t.shape + (6,))
        y[:, se.R], y[:, se.Z], y[:, se.PSI] = r[0], z[0], psi
        y[:, se.H] = -0.5 * (c_m + c_phi)
        with np.errstate(invalid="ignore"):
            y[:, se.Q] = -0.5 * r[0] * (dc_m + dc_phi)
        y[:, se.GAMMA] = p.gamma_theta(t)
        return y.reshape(np.shape(sigma) + (6,))

    def grid_field(self, B, u, sigma):
        """(u_r, u_z) of a grid vector field u = [u_r; u_z] (u_r odd, u_z even) at
        ``sigma``, by its trigonometric series."""
        from ..evolve.spectral import cos_coefficients, sin_coefficients
        t = self.prof.theta_of_s(np.asarray(sigma).ravel() * self.length)
        return (np.sin(np.outer(t, B.k_sin)) @ sin_coefficients(B, u[:B.N]),
                np.cos(np.outer(t, B.k_cos)) @ cos_coefficients(B, u[B.N:]))


def from_evolve_grid(B, r, z, gamma, velocity, settings):
    """(mesh, X) of a Fourier-grid state; ``velocity`` (its U) starts the first Newton."""
    shape = GridShape(B, r, z, gamma)
    mesh, ends, nodes = mesh_state(shape.values, shape.length, settings)
    return mesh, initial_unknowns(mesh, ends, nodes, shape.length, velocity)


def from_evolve_record(record, settings):
    """(mesh, X, rate, t, front) of the final state of a ``tether evolve`` run record
    (:func:`tether.evolve.files.read_record`): the shape on an adapted collocation mesh,
    the time derivative of its node positions (for the first step's guess), its time and
    the lab height of its front pole.

    The algebraic unknowns are taken from the grid state as the first Newton's guess:
    the tension, U (the front pole's velocity) and the membrane flux r w_tau of the grid
    velocity; the pressure c is fitted by the stepper's first step."""
    from ..evolve.frame import Frame
    from ..evolve.spectral import basis
    st = record.state
    s = record.settings
    B = basis(len(st.r), s.q, s.n)
    fr = Frame(B, st.r, st.z, record.bond, 0.0, s.gauge)
    shape = GridShape(B, st.r, st.z, fr.gamma)
    mesh, ends, nodes = mesh_state(shape.values, shape.length, settings)
    u_r, u_z = shape.grid_field(B, fr.u, np.concatenate([mesh.nodes.ravel(), [0.0]]))
    U = float(u_z[-1])
    w_r, w_z = u_r[:-1].reshape(mesh.nodes.shape), u_z[:-1].reshape(mesh.nodes.shape) - U
    psi = nodes[..., eq.PSI]
    w_n = w_r * np.sin(psi) - w_z * np.cos(psi)
    nodes[..., eq.FLUX] = nodes[..., eq.R] * (w_r * np.cos(psi) + w_z * np.sin(psi))
    lay = layout(mesh)
    rate_nodes = np.zeros_like(nodes)
    rate_nodes[..., eq.R] = w_n * np.sin(psi)
    rate_nodes[..., eq.Z] = -w_n * np.cos(psi)
    rate = lay.join(np.zeros_like(ends), rate_nodes, np.zeros(eq.N_PARAM))
    # the grid is centred (centroid at z = 0), the collocation frame starts at the front
    # pole: z_front(lab) = z_offset + z_grid(front pole)
    front = float(st.z_offset + shape.values(np.array([0.0]))[0, se.Z])
    return (mesh, initial_unknowns(mesh, ends, nodes, shape.length, U), rate, float(st.t),
            front)


def from_steady_state(state):
    """(mesh, X) of a stationary state (:class:`tether.steady.state.SteadyState`): the
    same mesh and unknowns, with zero membrane flux and dilation."""
    mesh = state.mesh
    ends8, nodes8, p8 = state.split()
    ends = np.zeros((mesh.n_panels + 1, eq.N_COMP))
    nodes = np.zeros(mesh.nodes.shape + (eq.N_COMP,))
    ends[:, :eq.FLUX], nodes[..., :eq.FLUX] = ends8, nodes8
    params = np.array([p8[se.P_LEN], p8[se.P_U], p8[se.P_C], 0.0])
    return mesh, layout(mesh).join(ends, nodes, params)


def to_steady_state(delta, bond, mesh, X):
    """The stationary-solver state of panel unknowns (dropping the flux and the dilation):
    for the stationary solver's independent checks and measurements."""
    from ..steady.collocation import Layout
    from ..steady.problem import rigid_traction_at_nodes
    from ..steady.state import SteadyState
    ends, nodes, p = layout(mesh).split(X)
    lay8 = Layout(mesh, se.N_COMP, se.N_PARAM)
    X8 = lay8.join(ends[:, :eq.FLUX], nodes[..., :eq.FLUX],
                   np.array([p[eq.P_LEN], p[eq.P_U], p[eq.P_C]]))
    t_n, t_tau, rig, _, _ = rigid_traction_at_nodes(mesh, X8)
    return SteadyState(delta=delta, bond=bond, breaks=mesh.breaks, n=mesh.n, X=X8,
                       t_n=t_n, t_tau=t_tau, drag=rig.drag)
