"""Why a grid run is not yet the stationary state (docs/dynamics.md; the study
``studies/fig1_diagnosis.py`` applies it to the Fig. 1 run at t = 1): the dynamic state's
velocity resolved on finer grids (:func:`resampled_dynamic_state`), the stationary state
as a fixed point of the time stepper's equations (:func:`steady_state_on_evolve_grids`),
the dynamic state transferred exactly onto a collocation mesh (:func:`transfer_numbers`)
and the drift of a continued run (:func:`drift`).
"""
import time

import numpy as np

from .. import scene
from ..bie.quadrature import differentiation_matrix
from ..bie.single_layer import single_layer_matrix
from ..evolve.frame import Frame
from ..evolve.initial import initial_state
from ..evolve.profiles import SpectralProfile
from ..evolve.record import measurements
from ..evolve.remesh import resolution_tail
from ..evolve.settings import EvolveSettings
from ..evolve.spectral import basis
from ..evolve.stepper import Evolver
from ..steady import shape_equation as se
from ..steady.collocation import Layout, Mesh
from ..steady.mesh import adapted_breaks
from ..steady.problem import rigid_traction_at_nodes
from ..steady.solve import solve_state
from ..steady.state import ConvergenceError, SteadySettings, SteadyState
from .handover import GridShape, complete_components


def frame_numbers(B, r, z, bond):
    """(frame, its numbers): U, the co-moving velocity / |U|, the shape-change rate, the
    surface divergence at the nodes and between them, the spectral tail of H."""
    fr = Frame(B, r, z, bond, 0.0)
    d = fr.diagnostics()
    U = d["velocity"]
    return fr, dict(N=B.N, velocity=U, comoving=d["rigid_residual"] / abs(U),
                    shape_rate=d["shape_rate"], divergence=d["divergence"],
                    divergence_gl=d["divergence_gl"],
                    tail=float(resolution_tail(B, r, z, fr.terms0["H"])))


def resampled_dynamic_state(rec, grids, log=None):
    """:func:`frame_numbers` of the record's state resampled (the same Fourier series) on
    grids of each N of ``grids``."""
    st = rec.state
    B0 = basis(len(st.r), rec.settings.q, rec.settings.n)
    prof = SpectralProfile(B0, st.r, st.z, np.zeros(len(st.r)))
    out = []
    for N in grids:
        B = basis(N, rec.settings.q, rec.settings.n)
        r, z = prof.r_theta(B.theta), prof.z_theta(B.theta)
        out.append(frame_numbers(B, r, z, rec.bond)[1])
        if log:
            log(f"  dynamic state, N = {N}: co-moving {out[-1]['comoving']:.2e} |U|, "
                f"shape rate {out[-1]['shape_rate']:.3f}")
    return out


def steady_state_on_evolve_grids(path, delta, bond, grids, log=None):
    """The stationary state put on evolve grids of N nodes (tether.evolve.initial.initial_state:
    sampled, equidistributed, centred) and given the evolve's own tension solve."""
    out = []
    for N in grids:
        s = EvolveSettings(N=N)
        st = initial_state(delta, path, s)
        out.append(frame_numbers(basis(N, s.q, s.n), st.r, st.z, bond)[1])
        if log:
            log(f"  stationary state, N = {N}: co-moving {out[-1]['comoving']:.2e} |U|, "
                f"shape rate {out[-1]['shape_rate']:.3f}, U = {out[-1]['velocity']:.9g}")
    return out


class Transfer(GridShape):
    """The dynamic state's r, z, psi, H, Q, gamma as exact functions of sigma = s / L
    (:class:`tether.dynamics.handover.GridShape`), with the area and volume slots of the
    stationary solver's components and the time stepper's traction."""

    def __init__(self, rec):
        st = rec.state
        self.B = basis(len(st.r), rec.settings.q, rec.settings.n)
        self.frame = Frame(self.B, st.r, st.z, rec.bond, 0.0)
        self.U = self.frame.diagnostics()["velocity"]
        super().__init__(self.B, st.r, st.z, self.frame.gamma)

    def values(self, sigma):
        shape = super().values(sigma)
        y = np.zeros(shape.shape[:-1] + (se.N_COMP,))
        y[..., :shape.shape[-1]] = shape
        return y

    def dynamic_traction(self, sigma):
        """(Df_r, Df_z) of the time stepper at sigma (its Fourier series)."""
        return self.grid_field(self.B, self.frame.Df, sigma)

    def mesh_state(self, settings, max_rounds=12):
        """(mesh, ends, nodes): the shape on a collocation mesh adapted to it as the
        stationary solver adapts its meshes."""
        breaks = np.linspace(0.0, 1.0, 49)
        for _ in range(max_rounds):
            mesh, ends, nodes = self._build(breaks, settings.n)
            new = adapted_breaks(mesh, nodes, settings)
            if new is None:
                return mesh, ends, nodes
            breaks = new
        raise RuntimeError("mesh adaptation did not settle")

    def _build(self, breaks, n):
        mesh = Mesh(np.asarray(breaks, dtype=float), n)
        nodes = self.values(mesh.nodes)
        ends = self.values(mesh.breaks)
        complete_components(mesh, ends, nodes, self.length)
        return mesh, ends, nodes


def transfer_numbers(rec, delta, log=None):
    """The record's state transferred exactly onto a collocation mesh: its traction
    against the stationary form U t_rig + c n (the collocation equations' defects), and
    what ``tether steady`` started from it gives."""
    settings = SteadySettings()
    tr = Transfer(rec)
    mesh, ends, nodes = tr.mesh_state(settings)
    U, L = tr.U, tr.length
    lay = Layout(mesh, se.N_COMP, se.N_PARAM)
    X = lay.join(ends, nodes, np.array([L, U, 0.0]))
    t_n, t_tau, _, _, mer = rigid_traction_at_nodes(mesh, X)
    # the dynamic traction on the collocation mesh: velocity and difference to U t_rig
    dfr, dfz = tr.dynamic_traction(mesh.nodes)
    u = single_layer_matrix(mer) @ np.concatenate([dfr, dfz])
    M = dfr.size
    comoving = max(np.max(np.abs(u[:M])), np.max(np.abs(u[M:] - U))) / abs(U)
    psi = nodes[..., se.PSI].ravel()
    df_tau = dfr * np.cos(psi) + dfz * np.sin(psi)
    tau_defect = np.abs(df_tau - U * t_tau.ravel())
    # collocation defects with the stationary traction and the best constant c
    D = differentiation_matrix(mesh.n)
    F0 = se.rhs(nodes, t_n, t_tau, np.array([L, U, 0.0]), rec.bond)
    dQ = (nodes[..., se.Q] @ D.T) * 2.0 / mesh.h[:, None]
    wgt = L * 0.5 * nodes[..., se.R]
    c = float(np.sum(wgt * (dQ - F0[..., se.Q])) / np.sum(wgt * wgt))
    F = se.rhs(nodes, t_n, t_tau, np.array([L, U, c]), rec.bond)
    defects = {}
    for comp in (se.R, se.Z, se.PSI, se.H, se.Q, se.GAMMA):
        dv = (nodes[..., comp] @ D.T) * 2.0 / mesh.h[:, None]
        defects[se.COMPONENTS[comp]] = dict(
            max_defect=float(np.max(np.abs(dv - F[..., comp]))),
            max_rhs=float(np.max(np.abs(F[..., comp]))))
    seed = SteadyState(delta=delta, bond=rec.bond, breaks=mesh.breaks, n=mesh.n,
                       X=lay.join(ends, nodes, np.array([L, U, c])), t_n=t_n, t_tau=t_tau)
    t0 = time.perf_counter()
    try:
        st = solve_state(delta, rec.bond, seed=seed, settings=settings)
        outcome = f"converged: U = {st.velocity:.9g}"
    except ConvergenceError as exc:
        outcome = f"no convergence: {str(exc)[:200]}"
    out = dict(panels=mesh.n_panels, area_error=float(ends[-1, se.AREA]
                                                       / (4 * np.pi + delta) - 1),
               volume_error=float(ends[-1, se.VOL] / scene.VOLUME - 1),
               comoving_on_collocation_mesh=float(comoving),
               max_tangential_traction_defect=float(np.max(tau_defect)),
               max_tangential_traction=float(np.max(np.abs(df_tau))),
               pressure_c=c, defects=defects, steady_from_transfer=outcome,
               steady_seconds=time.perf_counter() - t0)
    if log:
        log(f"  transfer: {mesh.n_panels} panels; co-moving velocity of the dynamic "
            f"traction {comoving:.2e} |U|; tangential traction defect "
            f"{np.max(tau_defect):.1f} (traction up to {np.max(np.abs(df_tau)):.0f}); Q "
            f"defect {defects['Q']['max_defect']:.0f}; steady from it: {outcome}")
    return out


def state_numbers(rec):
    """U, r, L, R2, the co-moving velocity and the shape-change rate of the record's
    state."""
    ev = Evolver(rec.delta, rec.bond, rec.state, rec.settings)
    ev.frame()
    d, m = ev.last_diag, measurements(ev)
    return dict(time=rec.state.t, velocity=d["velocity"], tether_radius=m["tether_radius"],
                tether_length=m["tether_length"], daughter_radius=m["daughter_radius"],
                comoving=d["rigid_residual"] / abs(d["velocity"]), shape_rate=d["shape_rate"])


def drift(start, end):
    """{quantity: its rate of change per unit time} from the :func:`state_numbers`
    ``start`` at t = 0 of a continued run to its ``end``."""
    dt = end["time"]
    return {k: (end[k] - start[k]) / dt
            for k in ("velocity", "tether_length", "daughter_radius", "tether_radius")}
