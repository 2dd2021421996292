r"""Linear stability of a stationary state on the collocation panels: the generalised
eigenproblem of the linearised step equations.

About a stationary state X* (co-moving velocity w = 0, traction t* = U t_rig) a small
perturbation e^{lambda t} (dX, dt) of the unknowns and the traction obeys the linearised
equations of :mod:`tether.dynamics.step` with the time derivative of the node positions
x' = lambda dx:

    A dX + B dt + C lambda zeta = 0,
    S~ dt + K dX - D dX - lambda zeta n = 0,          zeta = n . dx,

A the collocation Jacobian at fixed traction (U's column through t_rig), B = dF/dt,
C = dF/dw_n (the membrane flux equation), D the flux's part of the velocity
(F / r along tau), K the single layer's shape derivative applied to t*
(:mod:`tether.dynamics.kernel`, central differences) and S~ the deflated single layer.
Only zeta, the normal displacement at the M nodes, carries lambda, so with L0 the matrix
of lambda = 0 (the Newton matrix of an infinitely long step: the stationary problem's
exact Jacobian)

    G zeta = zeta / lambda,      G = -P L0^-1 [C; -n],      P: (dX, dt) -> zeta,

an M x M standard eigenproblem (M solves with the factorised L0).  The front pole's frame,
the arclength parametrisation and the area and volume conditions are built into the
unknowns, so the spectrum has no neutral modes: no translation, no tangential motion of
the nodes, no change of A or V.  The largest real part, -1/tau, sets the relaxation time
of the final approach; a positive one is a growing mode.  Left eigenvectors (the
amplitude functionals) come with the right ones.
"""
import time

import numpy as np
import scipy.linalg

from ..analysis.markdown import markdown_table
from . import equations as eq
from .kernel import kernel_columns
from .step import StepEquations, layout


#: |mu| / max |mu| below which an eigenvalue of G counts as mu = 0 (lambda infinite)
INFINITE = 1e-9


def linearised_operator(delta, bond, mesh, X):
    """(G, pieces): the M x M operator of the module docstring at the stationary X."""
    lay = layout(mesh)
    nodes = lay.split(X)[1]
    zeros = np.zeros(mesh.nodes.shape)
    eqs = StepEquations(mesh, delta, bond, 0.0, zeros, zeros)
    seconds = {}
    t0 = time.perf_counter()
    ev = eqs.evaluate(X)
    jac = eqs.local_jacobians(X, ev)
    t = np.concatenate([ev["t_r"].ravel(), ev["t_z"].ravel()])
    t1 = time.perf_counter()
    K = kernel_columns(mesh, X, t, S=ev["op"].S, central=True)
    t2 = time.perf_counter()
    solve = eqs.factor(X, ev, jac, K)
    psi = nodes[..., eq.PSI]
    M = psi.size
    n_r, n_z = np.sin(psi).ravel(), -np.cos(psi).ravel()
    # C zeta: the flux equation's dependence on w_n, node by node (as dF/dt's)
    _, _, _, jw, _ = eq.rhs_jacobians(nodes, ev["t_r"], ev["t_z"], ev["w_n"],
                                      lay.split(X)[2], bond)
    f_nodes, f_ends = eqs._traction_forcing(jw[..., None].repeat(2, axis=-1))
    unit = np.concatenate([np.eye(M), np.zeros((M, M))])     # zeta at a node, as "t_r"
    C = eqs._traction_rows(f_nodes, f_ends, unit)            # (size, M)
    normal = np.concatenate([np.diag(n_r), np.diag(n_z)])    # (2M, M): zeta -> zeta n
    # L0 [dX; dt] = [-C; n] zeta  (solve(F, r2) solves L0 v = [-F; r2])
    V = solve(C, normal)                                     # dX of each unit zeta
    dX_nodes = np.stack([lay.split(V[:, j])[1] for j in range(M)], axis=-1)
    P_zeta = (n_r[:, None] * dX_nodes[..., eq.R, :].reshape(M, M)
              + n_z[:, None] * dX_nodes[..., eq.Z, :].reshape(M, M))
    G = P_zeta
    seconds.update(evaluate=t1 - t0, kernel=t2 - t1, operator=time.perf_counter() - t2)
    return G, dict(seconds=seconds, velocity=float(lay.split(X)[2][eq.P_U]),
                   residual=float(np.max(np.abs(ev["F"]))), n_nodes=M, responses=V)


def spectrum(delta, bond, mesh, X, count=12):
    """The eigenvalues lambda = 1 / mu of the linearisation (mu those of G), largest
    real part first, with right and left eigenvectors (zeta at the nodes): dict."""
    G, info = linearised_operator(delta, bond, mesh, X)
    t0 = time.perf_counter()
    mu, vl, vr = scipy.linalg.eig(G, left=True, right=True)
    # mu = 0: infinite lambda, the normal displacements that the constraints (area,
    # volume) exclude; they sit at rounding, ~1e-12 of the rest
    keep = np.abs(mu) > INFINITE * np.max(np.abs(mu))
    info["infinite"] = int(np.sum(~keep))
    lam = 1.0 / mu[keep]
    order = np.argsort(-lam.real)
    lam, vr, vl = lam[order], vr[:, keep][:, order], vl[:, keep][:, order]
    info["seconds"]["eig"] = time.perf_counter() - t0
    info.update(eigenvalues=lam[:count], right=vr[:, :count], left=vl[:, :count],
                all_eigenvalues=lam)
    return info


def mode_unknowns(info, k=0):
    """The change of every unknown along mode k of :func:`spectrum`, and its normal
    displacement at the nodes: (dX, zeta), real parts, in one normalisation.  (The
    responses of L0 to the eigenvector z of G are dX = V z, whose normal displacement is
    G z = z / lambda.)"""
    z = info["right"][:, k]
    lam = info["eigenvalues"][k]
    phase = np.exp(-1j * np.angle(z[np.argmax(np.abs(z))]))
    return (info["responses"] @ z * phase).real, (z / lam * phase).real


def resolved_state(state, n=None, mesh_tol=None):
    """The stationary state re-solved with ``n`` nodes per panel and ``mesh_tol`` (each
    as the state's if None), from the state itself: (state, settings)."""
    from dataclasses import replace

    from ..steady.mesh import remesh_state
    from ..steady.solve import solve_state
    from ..steady.state import SteadySettings
    settings = SteadySettings()
    settings = replace(settings, n=state.n if n is None else int(n),
                       mesh_tol=settings.mesh_tol if mesh_tol is None else float(mesh_tol),
                       max_panels=400)
    seed = state if settings.n == state.n else remesh_state(state, state.breaks, settings.n)
    return solve_state(state.delta, state.bond, seed=seed, settings=settings), settings


def state_spectrum(state, n=None, mesh_tol=None, count=12):
    """The spectrum (:func:`spectrum`) of a stationary state re-solved at (n, mesh_tol):
    a dict with the eigenvalues, the state's U and node count and the timings."""
    from . import handover
    t0 = time.perf_counter()
    st, settings = resolved_state(state, n, mesh_tol)
    t_state = time.perf_counter() - t0
    mesh, X = handover.from_steady_state(st)
    out = spectrum(st.delta, st.bond, mesh, X, count=count)
    out["seconds"]["state"] = t_state
    out.update(n=settings.n, mesh_tol=settings.mesh_tol, panels=mesh.n_panels,
               state_velocity=st.velocity, state_residual=st.info["residual"])
    return out


#: the resolutions of the convergence check: (nodes per panel, mesh_tol); the first is
#: tether steady's default, the reference of the others
VARIANTS = ((16, 1e-10), (16, 1e-8), (12, 1e-10), (20, 1e-10))
#: eigenvalues that count as agreeing across the variants (relative)
AGREEMENT = 1e-2


def convergence(rows, count=3):
    """Whether the ``count`` leading eigenvalues of every row agree with the first row's
    to AGREEMENT (relative): dict(converged, worst) -- the worst relative difference."""
    ref = np.array([complex(*e) for e in rows[0]["eigenvalues"][:count]])
    worst = 0.0
    for row in rows[1:]:
        lam = np.array([complex(*e) for e in row["eigenvalues"][:count]])
        worst = max(worst, float(np.max(np.abs(lam - ref) / np.abs(ref))))
    return dict(converged=bool(worst <= AGREEMENT), worst=worst, compared=count)


def study_case(state, variants=VARIANTS, count=12, progress=None):
    """The spectra of a stationary state at every resolution of ``variants``: a dict for
    the study's JSON (rows in the order of ``variants``, eigenvalues as [re, im])."""
    rows = []
    for n, mesh_tol in variants:
        r = state_spectrum(state, n, mesh_tol, count=count)
        rows.append(dict(n=r["n"], mesh_tol=r["mesh_tol"], panels=r["panels"],
                         nodes=r["n_nodes"], velocity=r["state_velocity"],
                         residual=r["state_residual"], fast=r["infinite"],
                         eigenvalues=[[float(v.real), float(v.imag)]
                                      for v in r["eigenvalues"]],
                         seconds={k: float(v) for k, v in r["seconds"].items()}))
        if progress:
            lam = rows[-1]["eigenvalues"][0][0]
            progress(f"Delta {state.delta:g}, Bo {state.bond:g}, n = {n}, mesh_tol = "
                     f"{mesh_tol:g}: {rows[-1]['nodes']} nodes, slowest {lam:.6g}")
    lam = rows[0]["eigenvalues"][0]
    return dict(delta=float(state.delta), bo=float(state.bond), rows=rows,
                slowest=lam, relaxation_time=float(-1.0 / lam[0]) if lam[0] < 0 else None,
                stable=bool(all(row["eigenvalues"][0][0] < 0 for row in rows)),
                convergence=convergence(rows))


def markdown(cases):
    """The study's table: one row per case and resolution."""
    rows = []
    for case in cases:
        conv = case["convergence"]
        for i, row in enumerate(case["rows"]):
            agree = (f"{'yes' if conv['converged'] else 'no'} (worst {conv['worst']:.1e})"
                     if i == 0 else "")
            rows.append([f"({case['delta']:g}, {case['bo']:g})", row["n"], row["mesh_tol"],
                         row["nodes"], row["velocity"],
                         ", ".join(_eig(e) for e in row["eigenvalues"][:3]),
                         -1.0 / row["eigenvalues"][0][0], agree])
    header = ["(Delta, Bo)", "n", "mesh_tol", "nodes", "U", "three slowest eigenvalues",
              "tau = -1/lambda_1", "leading three agree"]
    formats = [None, None, "g", None, ".9g", None, ".5g", None]
    return "\n".join(markdown_table(header, rows, formats)) + "\n"


def _eig(e):
    return f"{e[0]:.6g}" + (f" {e[1]:+.3g}i" if abs(e[1]) > 1e-9 else "")


def main(argv=None):
    """python -m tether.dynamics.stability case STATE.h5 OUT.json [--variants n:tol,...]
    python -m tether.dynamics.stability combine OUT.json OUT.md CASE.json [CASE.json ...]"""
    import argparse
    import json
    import sys

    from ..atomic import atomic_output
    from ..steady.files import read_state
    from ..version import code_version
    p = argparse.ArgumentParser(description="Spectra of stationary states on the "
                                "collocation panels at several resolutions.")
    sub = p.add_subparsers(dest="what", required=True)
    c = sub.add_parser("case", help="one state at every resolution (JSON)")
    c.add_argument("state")
    c.add_argument("out")
    c.add_argument("--variants", default=",".join(f"{n}:{t:g}" for n, t in VARIANTS),
                   help="comma-separated n:mesh_tol pairs, the reference first")
    c.add_argument("--count", type=int, default=12)
    m = sub.add_parser("combine", help="the cases' JSON and Markdown table")
    m.add_argument("out_json")
    m.add_argument("out_md")
    m.add_argument("cases", nargs="+")
    a = p.parse_args(argv)
    if a.what == "case":
        variants = [(int(v.split(":")[0]), float(v.split(":")[1]))
                    for v in a.variants.split(",")]
        case = study_case(read_state(a.state), variants, a.count,
                          progress=lambda msg: print(msg, file=sys.stderr, flush=True))
        case["version"] = code_version()
        with atomic_output(a.out) as tmp, open(tmp, "w") as f:
            json.dump(case, f, indent=1)
        return 0
    cases = [json.load(open(path)) for path in a.cases]
    with atomic_output(a.out_json) as tmp, open(tmp, "w") as f:
        json.dump(dict(cases=cases), f, indent=1)
    with atomic_output(a.out_md) as tmp, open(tmp, "w") as f:
        f.write(markdown(cases))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
