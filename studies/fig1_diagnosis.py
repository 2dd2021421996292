"""Why the Fig. 1 run at t = 1 is not the stationary state: the numbers of docs/dynamics.md.

Usage: python studies/fig1_diagnosis.py --evolve data/full/evolve/fig1.h5
           --steady data/full/states/d0.97/bo490.h5 [--continued RUN.h5] --out OUT.json

1. Resolution of the dynamic state's velocity: its co-moving velocity max |u - U e_z| / |U|
   and relative shape-change rate max |sigma| kappa_max (tether.evolve.stepper) with the shape
   resampled (same Fourier series) on grids of N = 352-1024 nodes.
2. The stationary state as a fixed point of the time stepper's equations: the
   `tether steady` shape on evolve grids of N = 1024, 1408, 1760 (equidistributed), with
   the evolve's own tension solve: co-moving velocity, shape-change rate, U.
3. Exact transfer of the dynamic state onto a collocation mesh: its traction against the
   stationary form U t_rig + c n, component by component (the defects of the collocation
   equations), and the result of `tether steady` started from it.
4. With --continued (a run started from the final state of --evolve): the drift of U, L,
   R2 and r per unit time.

All numbers go to OUT.json; a one-line summary per item to stderr.  One core; ~5 minutes
(item 2 at N = 1760 dominates).
"""
import argparse
import sys
import time

import numpy as np

from tether import code_version, threads
from tether.steady import shape_equation as se
from tether import scene
from tether.steady.mesh import adapted_breaks
from tether.steady.problem import rigid_traction_at_nodes
from tether.steady.solve import solve_state
from tether.steady.state import ConvergenceError, SteadySettings, SteadyState
from tether.atomic import write_json_and_markdown
from tether.steady.collocation import Layout, Mesh, integration_matrix
from tether.evolve.files import read_record
from tether.evolve.frame import Frame
from tether.evolve.initial import initial_state
from tether.evolve.profiles import SpectralProfile
from tether.evolve.record import measurements
from tether.evolve.remesh import resolution_tail
from tether.evolve.settings import EvolveSettings
from tether.evolve.spectral import basis
from tether.dynamics.handover import GridShape
from tether.evolve.stepper import Evolver
from tether.steady.files import read_attrs
from tether.bie.quadrature import differentiation_matrix, gauss_legendre
from tether.bie.single_layer import single_layer_matrix


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def frame_numbers(B, r, z, bond):
    fr = Frame(B, r, z, bond, 0.0)
    d = fr.diagnostics()
    U = d["velocity"]
    return fr, dict(N=B.N, velocity=U, comoving=d["rigid_residual"] / abs(U),
                    shape_rate=d["shape_rate"], divergence=d["divergence"],
                    divergence_gl=d["divergence_gl"],
                    tail=float(resolution_tail(B, r, z, fr.terms0["H"])))


def resampled_dynamic_state(rec, grids):
    st = rec.state
    B0 = basis(len(st.r), rec.settings.q, rec.settings.n)
    prof = SpectralProfile(B0, st.r, st.z, np.zeros(len(st.r)))
    out = []
    for N in grids:
        B = basis(N, rec.settings.q, rec.settings.n)
        r, z = prof.r_theta(B.theta), prof.z_theta(B.theta)
        out.append(frame_numbers(B, r, z, rec.bond)[1])
        log(f"  dynamic state, N = {N}: co-moving {out[-1]['comoving']:.2e} |U|, "
            f"shape rate {out[-1]['shape_rate']:.3f}")
    return out


def steady_state_on_evolve_grids(path, delta, bond, grids):
    """The stationary state put on evolve grids of N nodes (tether.evolve.initial.initial_state:
    sampled, equidistributed, centred) and given the evolve's own tension solve."""
    out = []
    for N in grids:
        s = EvolveSettings(N=N)
        st = initial_state(delta, path, s)
        out.append(frame_numbers(basis(N, s.q, s.n), st.r, st.z, bond)[1])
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
        z0 = ends[0, se.Z]
        nodes[..., se.Z] -= z0
        ends[..., se.Z] -= z0
        ends[0, [se.R, se.Z, se.PSI, se.Q]] = 0.0
        ends[-1, [se.R, se.Q]] = 0.0
        ends[-1, se.PSI] = np.pi
        H_poles = mesh.interpolate(nodes[..., [se.H]], np.array([0.0, 1.0]))
        ends[0, se.H], ends[-1, se.H] = H_poles[0, 0], H_poles[1, 0]
        A = integration_matrix(n)
        _, w = gauss_legendre(n)
        L = self.length
        for comp, f in ((se.AREA, L * 2 * np.pi * nodes[..., se.R]),
                        (se.VOL, L * np.pi * nodes[..., se.R] ** 2
                         * np.sin(nodes[..., se.PSI]))):
            acc = 0.0
            for k in range(mesh.n_panels):
                h = mesh.h[k]
                nodes[k, :, comp] = acc + 0.5 * h * A @ f[k]
                ends[k, comp] = acc
                acc += 0.5 * h * w @ f[k]
            ends[-1, comp] = acc
        return mesh, ends, nodes


def transfer_numbers(rec, delta):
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
                              X=lay.join(ends, nodes, np.array([L, U, c])),
                              t_n=t_n, t_tau=t_tau)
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
    log(f"  transfer: {mesh.n_panels} panels; co-moving velocity of the dynamic traction "
        f"{comoving:.2e} |U|; tangential traction defect {np.max(tau_defect):.1f} "
        f"(traction up to {np.max(np.abs(df_tau)):.0f}); Q defect "
        f"{defects['Q']['max_defect']:.0f}; steady from it: {outcome}")
    return out


def state_numbers(rec):
    ev = Evolver(rec.delta, rec.bond, rec.state, rec.settings)
    ev.frame()
    d, m = ev.last_diag, measurements(ev)
    return dict(time=rec.state.t, velocity=d["velocity"], tether_radius=m["tether_radius"],
                tether_length=m["tether_length"], daughter_radius=m["daughter_radius"],
                comoving=d["rigid_residual"] / abs(d["velocity"]), shape_rate=d["shape_rate"])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--evolve", required=True)
    ap.add_argument("--steady", required=True)
    ap.add_argument("--continued", default=None)
    ap.add_argument("--out", required=True)
    ap.add_argument("--dynamic-grids", default="352,512,704,1024")
    ap.add_argument("--steady-grids", default="1024,1408,1760")
    args = ap.parse_args(argv)
    threads.limit(1)
    rec = read_record(args.evolve)
    res = dict(code_version=code_version(), delta=rec.delta, bo=rec.bond,
               evolve=args.evolve, steady=args.steady)
    res["steady_attrs"] = {k: float(v) for k, v in read_attrs(args.steady).items()
                           if k in ("velocity", "tether_radius", "tether_length",
                                    "daughter_radius", "meridian_length")}
    log("1. the dynamic state on finer grids")
    res["dynamic_state"] = state_numbers(rec)
    res["dynamic_resampled"] = resampled_dynamic_state(
        rec, [int(v) for v in args.dynamic_grids.split(",")])
    log("2. the stationary state on evolve grids")
    res["steady_on_evolve_grid"] = steady_state_on_evolve_grids(
        args.steady, rec.delta, rec.bond, [int(v) for v in args.steady_grids.split(",")])
    log("3. exact transfer of the dynamic state onto a collocation mesh")
    res["transfer"] = transfer_numbers(rec, rec.delta)
    if args.continued:
        log("4. drift of the continued run")
        cont = read_record(args.continued)
        a, b = res["dynamic_state"], state_numbers(cont)
        dt = b["time"]
        res["continued"] = dict(duration=dt, end=b, rates={
            k: (b[k] - a[k]) / dt for k in ("velocity", "tether_length", "daughter_radius",
                                            "tether_radius")})
        log(f"  over {dt:.3g}: " + ", ".join(f"d{k}/dt = {v:+.3g}"
                                            for k, v in res["continued"]["rates"].items()))
    write_json_and_markdown(res, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
