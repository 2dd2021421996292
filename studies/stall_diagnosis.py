"""Why the stationary continuation stalled on thin tethers (Delta = 0.93 at Bo ~ 900), measured.

Usage: python studies/stall_diagnosis.py --states S1.h5 S2.h5 ... --out OUT.json --md OUT.md

The states (tether steady files of one chain, increasing Bo, e.g. the range run's
d0.93/bo500, bo750, bo1000) are the probes; between the last two the study continues the
chain itself (thin-tether settings) to get states across Bo ~ 900.  What is measured, for
the three candidate causes and for the two other failures seen on the way:

1. **Quadrature of the traction on the thin tube**: t_rig at fixed shape, on the state's
   panels, on every panel split in two, and with 24 instead of 16 nodes per panel (the
   shape's panel polynomials resampled): the largest change of t . tau and t . n relative
   to max |t| (plain solve, and with the compartment pressures fixed).
2. **Conditioning of the first-kind solve**: the singular values of the deflated,
   equilibrated single layer; the smallest one against r^4 / L (the hydraulic resistance
   of the tube, tube radius r, length L); its singular vector (share of normal traction,
   mean normal traction on the daughter and the mother, its spread on the daughter); the
   change of t_rig when the state is perturbed by 1e-15 (relative, random: rounding), and
   the share of that change along the smallest singular vector; the change of U, r and R2
   when the traction is moved along the first two singular vectors (by 1e-6 of max |t|,
   frozen-traction Newton).
3. **The fixed point itself**: the leading eigenvalue mu of the outer map
   t -> t_rig(shape(t)) by power iteration (the ratio of successive distances to the fixed
   point, from a perturbation of 1e-4 max |t|), and the smallest singular value of the
   frozen-traction Jacobian (scaled; inverse iteration): mu = 1 makes the full problem's
   Jacobian singular (det J = det C_X det(I - G')).
4. **The first Newton of a step** (the crawl at large excess area): the error of the secant
   and of the aligned predictor against the converged state, and whether the
   frozen-traction Newton from each converges (directly, and by the homotopy).
5. **The old settings at the stall**: the outer iteration with the default settings on a
   state at Bo ~ 900, iteration by iteration (traction and state changes), and the
   independent residual against the mesh tolerance.

Writes OUT.json (every number) and OUT.md (its tables).  One core, about 3 CPU minutes
(152 s user + system on the range run's d0.93/bo500, bo750, bo1000, machine loaded).
"""
import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from tether import code_version, threads
from tether.analysis.markdown import markdown_table
from tether.analysis.measure import measure, profile_from_state
from tether.atomic import atomic_output
from tether.bie.rigid import ResistanceOperator, rigid_traction
from tether.steady import shape_equation as se
from tether.steady.collocation import Layout, Mesh, collocation_jacobian
from tether.steady.continuation import aligned_predict, predict, walk
from tether.steady.files import read_state
from tether.steady.mesh import remesh_state
from tether.steady.problem import ShapeProblem, frozen_homotopy, \
    rigid_traction_at_nodes
from tether.steady.solve import SolveLog, outer_iteration, solve_state
from tether.steady.state import ConvergenceError, SteadySettings, state_meridian, \
    state_scale
from tether.surface.meridian import Meridian

THIN = dict(uniform_pressure=True, reuse_factorisation=True, frozen_homotopy=True,
            rounding_floors=True, newton_krylov=False, max_panels=600)
#: Bond numbers between the last two input states at which the fixed point is probed
CROSSING = (800.0, 850.0, 875.0, 890.0, 900.0, 910.0, 925.0, 950.0)


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def resampled(state, mesh):
    """The meridian of ``state``'s panel polynomials (r, z, psi) on another mesh, and psi."""
    vals = state.mesh.interpolate(state.nodes, mesh.nodes)
    half = 0.5 * mesh.h[:, None] * state.length
    psi = vals[..., se.PSI]
    return Meridian(r=vals[..., se.R].copy(), z=vals[..., se.Z].copy(),
                    dr=half * np.cos(psi), dz=half * np.sin(psi)), psi


def split_mesh(mesh, factor=2, n=None):
    b = mesh.breaks
    breaks = np.concatenate([np.linspace(b[k], b[k + 1], factor + 1)[:-1]
                             for k in range(len(b) - 1)] + [b[-1:]])
    return Mesh(breaks, mesh.n if n is None else n)


def traction_components(res, psi):
    s, c = np.sin(psi), np.cos(psi)
    return (res.traction_r * s - res.traction_z * c, res.traction_r * c + res.traction_z * s)


def traction_refinement(st):
    """Item 1: t_rig at fixed shape on refined meshes, back at the state's nodes."""
    out = {}
    base_mesh = st.mesh
    for up in (False, True):
        mer, psi = resampled(st, base_mesh)
        t_n, t_tau = traction_components(rigid_traction(mer, uniform_pressure=up), psi)
        scale = max(np.max(np.abs(t_n)), np.max(np.abs(t_tau)))
        for name, mesh in (("split", split_mesh(base_mesh)),
                           ("order24", split_mesh(base_mesh, 1, 24))):
            mer2, psi2 = resampled(st, mesh)
            a, b = traction_components(rigid_traction(mer2, uniform_pressure=up), psi2)
            back_n = mesh.interpolate(a[..., None], base_mesh.nodes)[..., 0]
            back_t = mesh.interpolate(b[..., None], base_mesh.nodes)[..., 0]
            key = f"{name}{'_uniform_pressure' if up else ''}"
            out[key] = dict(t_n=float(np.max(np.abs(back_n - t_n)) / scale),
                            t_tau=float(np.max(np.abs(back_t - t_tau)) / scale),
                            unknowns=2 * mesh.n_panels * mesh.n)
    return out


def conditioning(st, m):
    """Item 2: the singular values, the near-null mode, noise, and the shape's response."""
    mer = state_meridian(st.mesh, st.X)
    op = ResistanceOperator(mer)
    A = op.deflated * op.row_scale[:, None] * op.col_scale[None, :]
    _, s, Vt = np.linalg.svd(A)
    N = mer.n_nodes
    nr, nz = mer.normal
    tr, tz = mer.tangent
    sarc = st.arclength().ravel()
    daughter = sarc > m["daughter_junction_s"]
    mother = sarc < m["neck_s"]
    w = op.weights[:N]
    v = Vt[-1] * op.col_scale
    vn = v[:N] * nr.ravel() + v[N:] * nz.ravel()
    vt = v[:N] * tr.ravel() + v[N:] * tz.ravel()

    def mean(x, sel):
        return float(np.sum((x * w)[sel]) / np.sum(w[sel]))

    out = dict(cond=float(s[0] / s[-1]), sigma_min=float(s[-1] / s[0]),
               sigma_2=float(s[-2] / s[0]),
               r4_over_L=float(m["tether_radius"] ** 4 / m["tether_length"]),
               mode_normal_share=float(np.linalg.norm(vn) / np.linalg.norm(np.hypot(vn, vt))),
               mode_mean_tn_daughter=mean(vn, daughter), mode_mean_tn_mother=mean(vn, mother),
               mode_spread_daughter=float(np.sqrt(mean((vn - mean(vn, daughter)) ** 2,
                                                       daughter))))
    # rounding noise of t_rig, plain and with the compartment pressures fixed
    rng = np.random.default_rng(7)
    for up in (False, True):
        t0 = rigid_traction(mer, uniform_pressure=up)
        base = np.concatenate([t0.traction_r.ravel(), t0.traction_z.ravel()])
        Xp = st.X * (1 + 1e-15 * rng.standard_normal(st.X.size))
        t1 = rigid_traction(state_meridian(st.mesh, Xp), uniform_pressure=up)
        d = np.concatenate([t1.traction_r.ravel(), t1.traction_z.ravel()]) - base
        c = Vt @ (d / op.col_scale)
        key = "uniform_pressure" if up else "plain"
        out[f"noise_{key}"] = float(np.max(np.abs(d)) / np.max(np.abs(base)))
        out[f"noise_share_mode1_{key}"] = float(abs(c[-1]) / np.linalg.norm(c))
        if up:
            out["pressure_correction"] = t0.pressure_correction
            out["pressure_mismatch"] = t0.pressure_mismatch
    # the shape's response to the traction moved along the first two modes
    prob = ShapeProblem(st.mesh, st.delta, st.bond)
    tn0, tt0, *_ = rigid_traction_at_nodes(st.mesh, st.X, True)
    X0, *_ = prob.newton(st.X, tn0, tt0, floor=1e-9)
    m0 = measure(profile_from_state(replace(st, X=X0)))
    psi = st.nodes[..., se.PSI]
    scale_t = max(np.max(np.abs(tn0)), np.max(np.abs(tt0)))
    for k in (1, 2):
        v = Vt[-k] * op.col_scale
        v = v / np.max(np.abs(v)) * scale_t
        vr, vz = v[:N].reshape(tn0.shape), v[N:].reshape(tn0.shape)
        dtn = vr * np.sin(psi) - vz * np.cos(psi)
        dtt = vr * np.cos(psi) + vz * np.sin(psi)
        X1, *_ = prob.newton(X0, tn0 + 1e-6 * dtn, tt0 + 1e-6 * dtt, floor=1e-9)
        m1 = measure(profile_from_state(replace(st, X=X1)))
        U0, U1 = Layout(st.mesh, se.N_COMP, se.N_PARAM).split(X0)[2][se.P_U], \
            Layout(st.mesh, se.N_COMP, se.N_PARAM).split(X1)[2][se.P_U]
        out[f"response_mode{k}"] = dict(
            U=float((U1 / U0 - 1) / 1e-6),
            r=float((m1["tether_radius"] / m0["tether_radius"] - 1) / 1e-6),
            R2=float((m1["daughter_radius"] / m0["daughter_radius"] - 1) / 1e-6))
    return out


def outer_eigenvalue(st, uniform_pressure=True, iterations=14, start=1e-4):
    """Item 3: leading eigenvalue of the outer map by power iteration (median of the last
    six ratios of distances to the fixed point, and their spread)."""
    prob = ShapeProblem(st.mesh, st.delta, st.bond)
    tn0, tt0, *_ = rigid_traction_at_nodes(st.mesh, st.X, uniform_pressure)
    X0, *_ = prob.newton(st.X, tn0, tt0, floor=1e-9)

    def G(tn, tt):
        X, *_ = prob.newton(X0, tn, tt, floor=1e-9)
        a, b, *_ = rigid_traction_at_nodes(st.mesh, X, uniform_pressure)
        return a, b

    gn, gt = G(tn0, tt0)
    rng = np.random.default_rng(0)
    h = start * np.max(np.abs(gt))
    tn, tt = gn + h * rng.standard_normal(gn.shape), gt + h * rng.standard_normal(gt.shape)
    ratios, last = [], None
    for _ in range(iterations):
        try:
            tn, tt = G(tn, tt)
        except ConvergenceError:
            break
        d = np.sqrt(np.sum((tn - gn) ** 2) + np.sum((tt - gt) ** 2))
        if last:
            ratios.append(d / last)
        last = d
    r = np.array(ratios[-6:])
    return dict(mu=float(np.median(r)) if len(r) else float("nan"),
                spread=float(np.ptp(r)) if len(r) else float("nan"),
                distance=float(last / np.sqrt(np.sum(gn ** 2) + np.sum(gt ** 2))))


def frozen_smallest_singular_value(st, iterations=30):
    """Item 3: the frozen-traction Jacobian, unknowns and rows scaled to O(1)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    prob = ShapeProblem(st.mesh, st.delta, st.bond)
    lay = prob.layout
    ends, nodes, p = lay.split(st.X)
    _, jy, jp = se.rhs_and_jacobians(nodes, st.t_n, st.t_tau, p, st.bond)
    J = sp.vstack([collocation_jacobian(lay, jy, jp), prob.bc_matrix]).tocsc()
    xs = state_scale(lay, st.X)
    rs = np.concatenate([xs[:lay.n_colloc], np.ones(lay.size - lay.n_colloc)])
    Js = (sp.diags(1 / rs) @ J @ sp.diags(xs)).tocsc()
    lu = spla.splu(Js)
    v = np.random.default_rng(0).standard_normal(Js.shape[0])
    for _ in range(iterations):
        w = lu.solve(lu.solve(v), trans="T")
        lam = np.linalg.norm(w)
        v = w / lam
    u = np.random.default_rng(1).standard_normal(Js.shape[0])
    for _ in range(iterations):
        w = Js.T @ (Js @ u)
        big = np.linalg.norm(w)
        u = w / big
    return dict(sigma_min=float(1 / np.sqrt(lam)), sigma_max=float(np.sqrt(big)))


def predictors(prev, st, true):
    """Item 4: the two predictors against the converged state, and the first Newton."""
    out = {}
    bo = true.bond
    for name, guess in (("secant", predict(st, prev, "bond", bo)),
                        ("aligned", aligned_predict(st, prev, "bond", bo))):
        ref = remesh_state(true, guess.breaks)
        lay = guess.layout
        scale = state_scale(lay, ref.X)
        nodes_err = lay.split(np.abs(guess.X - ref.X) / scale)[1].max(axis=(0, 1))
        t_scale = np.max(np.abs(ref.t_tau))
        res = dict(error={c: float(nodes_err[i]) for i, c in enumerate(se.COMPONENTS)},
                   t_n=float(np.max(np.abs(guess.t_n - ref.t_n)) / t_scale),
                   t_tau=float(np.max(np.abs(guess.t_tau - ref.t_tau)) / t_scale))
        prob = ShapeProblem(guess.mesh, st.delta, bo)
        try:
            prob.newton(guess.X, guess.t_n, guess.t_tau, max_iter=30)
            res["newton"] = "converged"
        except ConvergenceError as exc:
            res["newton"] = str(exc)
            try:
                frozen_homotopy(guess.mesh, (st.delta, st.bond, st.X, st.t_n, st.t_tau),
                                (st.delta, bo, guess.t_n, guess.t_tau), floor=1e-9)
                res["homotopy"] = "converged"
            except ConvergenceError as exc2:
                res["homotopy"] = str(exc2)
        out[name] = res
    out["step"] = [float(prev.bond), float(st.bond), float(bo)]
    return out


def old_settings_trace(seed, prev, bo):
    """Item 5: the default solver at ``bo`` from the secant prediction of ``seed`` and
    ``prev`` (as the default continuation steps), iteration by iteration."""
    settings = replace(SteadySettings(), max_panels=600, newton_krylov=False)
    guess = predict(seed, prev, "bond", bo)
    record = SolveLog()
    t0 = time.process_time()
    try:
        outer_iteration(guess.mesh, guess.X.copy(), guess.t_n, guess.t_tau, seed.delta, bo,
                        settings, record)
        outcome = "converged"
    except ConvergenceError as exc:
        outcome = str(exc)
    return dict(bo=bo, outcome=outcome, cpu_seconds=time.process_time() - t0,
                traction_change=[h["traction_change"] for h in record.history],
                state_change=[h["state_change"] for h in record.history],
                velocity=[h["velocity"] for h in record.history])


def residual_against_mesh(st, tols=(1e-10, 1e-11, 1e-12, 1e-13)):
    """Item 5: the independent residual and U, r on meshes of decreasing tolerance."""
    out = []
    for tol in tols:
        s = solve_state(st.delta, st.bond, seed=st,
                        settings=replace(SteadySettings(**THIN), mesh_tol=tol))
        m = measure(profile_from_state(s))
        out.append(dict(mesh_tol=tol, panels=s.mesh.n_panels, residual=s.info["residual"],
                        velocity=s.velocity, tether_radius=m["tether_radius"]))
    return out


def chain_through(st, prev, targets):
    """States at ``targets`` continued from ``st`` with the thin-tether settings."""
    settings = SteadySettings(**THIN)
    out = {}
    step = 25.0
    for bo in targets:
        path = []
        st, step, prev = walk(st, bo, "bond", settings, step, 0.5, 50.0, None, path, prev,
                              predictor="aligned", easy_outer=30)
        out[bo] = st
    return out


def markdown(result):
    lines = ["# The stall of the stationary continuation on thin tethers, measured", "",
             f"Code version {result['version']}; states of Delta = {result['delta']:g}.", "",
             "## Conditioning and quadrature at fixed shape", ""]
    rows = []
    for row in result["probes"]:
        c, q = row["conditioning"], row["quadrature"]
        split, split_p = q["split"], q["split_uniform_pressure"]
        rows.append([row["bo"], row["tether_radius"], row["tether_length"], c["sigma_min"],
                     c["r4_over_L"], c["sigma_2"],
                     f"{c['noise_plain']:.1e} / {c['noise_uniform_pressure']:.1e}",
                     c["noise_share_mode1_plain"],
                     f"{c['response_mode1']['U']:.2e}, {c['response_mode1']['R2']:.2e}",
                     f"{c['response_mode2']['U']:.2e}, {c['response_mode2']['R2']:.2e}",
                     f"{max(split['t_n'], split['t_tau']):.1e} / "
                     f"{max(split_p['t_n'], split_p['t_tau']):.1e}"])
    lines += markdown_table(
        ["Bo", "r", "L", "sigma_min / sigma_max", "r^4 / L", "sigma_2",
         "noise of t (plain / equal pressures)", "share of the noise on mode 1",
         "dU/U, dR2/R2 per unit t on mode 1", "on mode 2",
         "t change, panels split (plain / equal pressures)"], rows,
        [".1f", ".4g", ".3g", ".2e", ".2e", ".2e", None, ".3f", None, None, None])
    lines += ["", "## The fixed point", ""]
    lines += markdown_table(
        ["Bo", "r", "leading eigenvalue mu of the outer map", "spread",
         "smallest singular value of the frozen-traction Jacobian (scaled)"],
        [[row["bo"], row["tether_radius"], row["mu"], row["spread"], row["frozen_sigma_min"]]
         for row in result["crossing"]], [".1f", ".4g", ".3f", ".3f", ".3e"])
    if result.get("mu_crossing_bo"):
        lines += ["", f"mu = 1 at Bo = {result['mu_crossing_bo']:.1f} (linear interpolation)."]
    lines += ["", "Across these states U/Bo, r and L differ from a quartic in Bo by at most "
              + ", ".join(f"{v:.1e}" for v in result["smoothness"].values())
              + " of their ranges (" + ", ".join(result["smoothness"]) + ")."]
    p = result["predictors"]
    lines += ["", f"## The first Newton of a step (Bo {p['step'][0]:g}, {p['step'][1]:g} -> "
              f"{p['step'][2]:g})", ""]
    lines += markdown_table(
        ["predictor", "error psi", "error H", "error Q", "t_n", "t_tau", "frozen Newton",
         "homotopy"],
        [[name, p[name]["error"]["psi"], p[name]["error"]["H"], p[name]["error"]["Q"],
          p[name]["t_n"], p[name]["t_tau"], p[name]["newton"], p[name].get("homotopy", "-")]
         for name in ("secant", "aligned")],
        [None, ".2e", ".2e", ".2e", ".2e", ".2e", None, None])
    t = result["old_settings"]
    lines += ["", f"## The default settings at Bo = {t['bo']:.2f}", "",
              f"Outcome: {t['outcome']} ({len(t['traction_change'])} outer iterations, "
              f"{t['cpu_seconds']:.0f} CPU s).  Traction changes of the last ten: "
              + ", ".join(f"{x:.1e}" for x in t["traction_change"][-10:])
              + "; state changes: " + ", ".join(f"{x:.1e}" for x in t["state_change"][-10:])
              + ".", "", "## The independent residual against the mesh", ""]
    lines += markdown_table(
        ["mesh_tol", "panels", "residual", "U", "r"],
        [[row["mesh_tol"], row["panels"], row["residual"], row["velocity"],
          row["tether_radius"]] for row in result["residual_mesh"]],
        [".0e", None, ".1e", ".12g", ".12g"])
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", nargs="+", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--md", required=True)
    args = ap.parse_args(argv)
    threads.limit(1)
    t_start = time.process_time()
    states = [read_state(p) for p in args.states]
    rigid_traction(state_meridian(states[0].mesh, states[0].X))  # load the kernels
    result = dict(version=code_version(), delta=states[0].delta, probes=[], crossing=[])
    # the states across the crossing, continued from the next-to-last input state
    between = [b for b in CROSSING if states[-2].bond < b < states[-1].bond]
    base = states[-2]
    log(f"continuing from Bo {base.bond:g} to {between}")
    chain = chain_through(base, base.info.get("previous"), between)
    probes = [s for s in states] + [chain[b] for b in between if b in (900.0,)]
    for st in sorted(probes, key=lambda s: s.bond):
        m = measure(profile_from_state(st))
        log(f"Bo {st.bond:g}: quadrature, conditioning")
        result["probes"].append(dict(bo=st.bond, tether_radius=m["tether_radius"],
                                     tether_length=m["tether_length"],
                                     quadrature=traction_refinement(st),
                                     conditioning=conditioning(st, m)))
    for bo, st in sorted(chain.items()):
        m = measure(profile_from_state(st))
        e = outer_eigenvalue(st)
        e.update(bo=bo, tether_radius=m["tether_radius"], tether_length=m["tether_length"],
                 velocity=st.velocity,
                 frozen_sigma_min=frozen_smallest_singular_value(st)["sigma_min"])
        if bo == 900.0:
            e["mu_plain_traction"] = outer_eigenvalue(st, uniform_pressure=False)["mu"]
        log(f"Bo {bo:g}: mu = {e['mu']:.4f} (spread {e['spread']:.3f})")
        result["crossing"].append(e)
    # is the branch smooth across the crossing?  a quartic in Bo through U/Bo, r and L
    rows = result["crossing"]
    bo = np.array([row["bo"] for row in rows])
    result["smoothness"] = {}
    for name, y in (("U/Bo", np.array([row["velocity"] for row in rows]) / bo),
                    ("r", np.array([row["tether_radius"] for row in rows])),
                    ("L", np.array([row["tether_length"] for row in rows]))):
        fit = np.polyval(np.polyfit(bo, y, 4), bo)
        result["smoothness"][name] = float(np.max(np.abs(y - fit)) / np.ptp(y))
    mus = [(row["bo"], row["mu"]) for row in result["crossing"]]
    for (b0, m0), (b1, m1) in zip(mus[:-1], mus[1:]):
        if m0 < 1.0 <= m1:
            result["mu_crossing_bo"] = b0 + (1.0 - m0) * (b1 - b0) / (m1 - m0)
    # the first Newton of a step: from the states at the first two crossing points to a
    # step twice as long
    b = sorted(chain)
    prev, st = chain[b[0]], chain[b[1]]
    target = solve_state(st.delta, st.bond + 2 * (st.bond - prev.bond),
                         seed=aligned_predict(st, prev, "bond",
                                              st.bond + 2 * (st.bond - prev.bond)),
                         settings=SteadySettings(**THIN))
    log("predictors")
    result["predictors"] = predictors(prev, st, target)
    near = chain[900.0] if 900.0 in chain else chain[b[-1]]
    log("default settings near the stall")
    before = chain[max(b for b in chain if b < near.bond)]
    result["old_settings"] = old_settings_trace(near, before, near.bond + 0.5)
    log("residual against the mesh")
    result["residual_mesh"] = residual_against_mesh(near)
    result["cpu_seconds"] = time.process_time() - t_start
    with atomic_output(args.out) as tmp:
        Path(tmp).write_text(json.dumps(result, indent=1))
    with atomic_output(args.md) as tmp:
        Path(tmp).write_text(markdown(result))
    log(f"done in {result['cpu_seconds']:.0f} CPU s")


if __name__ == "__main__":
    main()
