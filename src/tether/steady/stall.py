"""Probes of the stationary solver where its continuation stalls on thin tethers.

Each probe measures one candidate cause on a given state (docs/theory.md, "Thin tethers"):

- the quadrature of the rigid traction at fixed shape (:func:`traction_refinement`: the
  state's panel polynomials resampled on split panels or more nodes per panel);
- the conditioning of the first-kind solve (:func:`equilibrated_svd` of the deflated,
  equilibrated single layer, :func:`near_null_mode_profile` of its smallest singular
  vector, :func:`rounding_noise`: the traction's change under a relative perturbation of
  the state at rounding level);
- the fixed point t -> t_rig(shape(t)) of the outer iteration (:func:`outer_eigenvalue`:
  its leading eigenvalue by :func:`power_ratio`) and the frozen-traction Jacobian
  (:func:`frozen_smallest_singular_value`);
- the first Newton of a continuation step (:func:`predictor_errors`) and the default
  settings' outer iteration, iteration by iteration (:func:`default_settings_trace`).

:func:`continue_through` continues a chain with the thin-tether settings
(:func:`thin_tether_settings`) to the Bond numbers probed.
"""
import time
from dataclasses import replace

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..bie.rigid import rigid_traction
from ..surface.meridian import Meridian
from . import shape_equation as se
from .collocation import Mesh, collocation_jacobian
from .continuation import aligned_predict, predict, walk
from .mesh import remesh_state
from .problem import ShapeProblem, frozen_homotopy, rigid_traction_at_nodes
from .solve import SolveLog, outer_iteration
from .state import THIN_TETHER_SWITCHES, ConvergenceError, SteadySettings, state_meridian, \
    state_scale

#: the Newton floor of the frozen-traction solves of the probes (relative to the state
#: scale; :meth:`tether.steady.problem.ShapeProblem.newton`)
NEWTON_FLOOR = 1e-9


def thin_tether_settings(max_panels):
    """The thin-tether settings (``tether steady --thin-tethers``) with ``max_panels``."""
    return SteadySettings(**{name: True for name in THIN_TETHER_SWITCHES},
                          newton_krylov=False, max_panels=max_panels)


def split_mesh(mesh, factor=2, n=None):
    """``mesh`` with every panel split into ``factor`` equal panels of ``n`` nodes (default:
    the mesh's own)."""
    if factor < 1:
        raise ValueError(f"factor: {factor} panels per panel, need at least 1")
    b = mesh.breaks
    breaks = np.concatenate([np.linspace(b[k], b[k + 1], factor + 1)[:-1]
                             for k in range(len(b) - 1)] + [b[-1:]])
    return Mesh(breaks, mesh.n if n is None else n)


def resampled_meridian(state, mesh):
    """The meridian of ``state``'s panel polynomials of r, z, psi at the nodes of
    ``mesh`` (dr, dz from psi and the state's length), and psi there."""
    vals = state.mesh.interpolate(state.nodes, mesh.nodes)
    half = 0.5 * mesh.h[:, None] * state.length
    psi = vals[..., se.PSI]
    return Meridian(r=vals[..., se.R].copy(), z=vals[..., se.Z].copy(),
                    dr=half * np.cos(psi), dz=half * np.sin(psi)), psi


def normal_and_tangential(traction_r, traction_z, psi):
    """(t . n, t . tau) of a traction (r, z components) on a meridian of tangent angle psi:
    tau = (cos psi, sin psi), n = (sin psi, -cos psi)."""
    s, c = np.sin(psi), np.cos(psi)
    return traction_r * s - traction_z * c, traction_r * c + traction_z * s


def _components(mer, psi, uniform_pressure):
    res = rigid_traction(mer, uniform_pressure=uniform_pressure)
    return normal_and_tangential(res.traction_r, res.traction_z, psi)


def traction_refinement(state):
    """The rigid traction at ``state``'s fixed shape on every panel split in two
    ('split') and with 24 nodes per panel ('order24'), plain and with the compartment
    pressures fixed ('_uniform_pressure'): the largest change of t . n and t . tau at the
    state's nodes relative to max |t|, and the unknowns of the refined solve."""
    out = {}
    base_mesh = state.mesh
    for uniform in (False, True):
        mer, psi = resampled_meridian(state, base_mesh)
        t_n, t_tau = _components(mer, psi, uniform)
        scale = max(np.max(np.abs(t_n)), np.max(np.abs(t_tau)))
        for name, mesh in (("split", split_mesh(base_mesh)),
                           ("order24", split_mesh(base_mesh, 1, 24))):
            a, b = _components(*resampled_meridian(state, mesh), uniform)
            back_n = mesh.interpolate(a[..., None], base_mesh.nodes)[..., 0]
            back_t = mesh.interpolate(b[..., None], base_mesh.nodes)[..., 0]
            key = name + ("_uniform_pressure" if uniform else "")
            out[key] = dict(t_n=float(np.max(np.abs(back_n - t_n)) / scale),
                            t_tau=float(np.max(np.abs(back_t - t_tau)) / scale),
                            unknowns=2 * mesh.n_panels * mesh.n)
    return out


def equilibrated_svd(op):
    """(singular values, right singular vectors V^T) of the equilibrated deflated single
    layer of a :class:`tether.bie.rigid.ResistanceOperator` (the matrix it factorises);
    ``Vt[-1] * op.col_scale`` is the near-null traction [t_r; t_z]."""
    A = op.deflated * op.row_scale[:, None] * op.col_scale[None, :]
    _, s, Vt = np.linalg.svd(A)
    return s, Vt


def near_null_mode_profile(mer, op, mode, daughter, mother):
    """What the traction ``mode`` ([t_r; t_z] at the nodes of ``mer``) is: the share of
    its normal component, its weighted mean normal component on the nodes ``daughter`` and
    ``mother`` (boolean masks), and the spread of the normal component on the daughter."""
    N = mer.n_nodes
    nr, nz = mer.normal
    tr, tz = mer.tangent
    w = op.weights[:N]
    vn = mode[:N] * nr.ravel() + mode[N:] * nz.ravel()
    vt = mode[:N] * tr.ravel() + mode[N:] * tz.ravel()

    def mean(x, sel):
        return float(np.sum((x * w)[sel]) / np.sum(w[sel]))

    return dict(mode_normal_share=float(np.linalg.norm(vn) / np.linalg.norm(np.hypot(vn, vt))),
                mode_mean_tn_daughter=mean(vn, daughter), mode_mean_tn_mother=mean(vn, mother),
                mode_spread_daughter=float(np.sqrt(mean((vn - mean(vn, daughter)) ** 2,
                                                        daughter))))


def rounding_noise(state, op, Vt, rng, relative=1e-15):
    """The change of the rigid traction when every unknown of ``state`` is multiplied by
    1 + ``relative`` N(0, 1) (``rng``; one draw plain, then one with the compartment
    pressures fixed): its max relative to max |t| ('noise_plain', 'noise_uniform_pressure')
    and the share of its component (in the equilibrated variables) along the smallest
    singular vector (``Vt[-1]`` of :func:`equilibrated_svd` of ``op``, the state's
    operator); with the pressures fixed also the correction made and the pressure
    mismatch before it."""
    mer = state_meridian(state.mesh, state.X)
    out = {}
    for uniform in (False, True):
        t0 = rigid_traction(mer, uniform_pressure=uniform)
        base = np.concatenate([t0.traction_r.ravel(), t0.traction_z.ravel()])
        Xp = state.X * (1 + relative * rng.standard_normal(state.X.size))
        t1 = rigid_traction(state_meridian(state.mesh, Xp), uniform_pressure=uniform)
        d = np.concatenate([t1.traction_r.ravel(), t1.traction_z.ravel()]) - base
        c = Vt @ (d / op.col_scale)
        key = "uniform_pressure" if uniform else "plain"
        out[f"noise_{key}"] = float(np.max(np.abs(d)) / np.max(np.abs(base)))
        out[f"noise_share_mode1_{key}"] = float(abs(c[-1]) / np.linalg.norm(c))
        if uniform:
            out["pressure_correction"] = t0.pressure_correction
            out["pressure_mismatch"] = t0.pressure_mismatch
    return out


def frozen_shapes_along_modes(state, Vt, col_scale, modes=(1, 2), amplitude=1e-6):
    """The frozen-traction solution X0 for ``state``'s rigid traction (compartment
    pressures fixed), and {k: X} for that traction moved by ``amplitude`` max |t| along
    the k-th smallest singular vector (``Vt[-k] * col_scale``, scaled to max 1)."""
    prob = ShapeProblem(state.mesh, state.delta, state.bond)
    tn0, tt0, *_ = rigid_traction_at_nodes(state.mesh, state.X, True)
    X0, *_ = prob.newton(state.X, tn0, tt0, floor=NEWTON_FLOOR)
    psi = state.nodes[..., se.PSI]
    scale_t = max(np.max(np.abs(tn0)), np.max(np.abs(tt0)))
    N = tn0.size
    moved = {}
    for k in modes:
        v = Vt[-k] * col_scale
        v = v / np.max(np.abs(v)) * scale_t
        vr, vz = v[:N].reshape(tn0.shape), v[N:].reshape(tn0.shape)
        dtn, dtt = normal_and_tangential(vr, vz, psi)
        moved[k], *_ = prob.newton(X0, tn0 + amplitude * dtn, tt0 + amplitude * dtt,
                                   floor=NEWTON_FLOOR)
    return X0, moved


def power_ratio(G, fixed, start, iterations=14, last=6):
    """The leading eigenvalue of the map ``G`` at its fixed point ``fixed`` (a tuple of
    arrays; ``G`` maps such a tuple to one) by power iteration from ``start``: the ratios
    of successive distances to ``fixed``.  Returns (median of the last ``last`` ratios,
    their spread max - min, the final distance relative to |fixed|); NaN for the first
    two when fewer than two iterates were made.  The iteration stops early where ``G``
    raises :class:`tether.steady.state.ConvergenceError`."""
    x, ratios, previous = start, [], None
    for _ in range(iterations):
        try:
            x = G(*x)
        except ConvergenceError:
            break
        d = np.sqrt(sum(np.sum((a - g) ** 2) for a, g in zip(x, fixed)))
        if previous:
            ratios.append(d / previous)
        previous = d
    r = np.array(ratios[-last:])
    size = np.sqrt(sum(np.sum(g ** 2) for g in fixed))
    return (float(np.median(r)) if len(r) else float("nan"),
            float(np.ptp(r)) if len(r) else float("nan"),
            float(previous / size) if previous is not None else float("nan"))


def outer_eigenvalue(state, uniform_pressure=True, iterations=14, start=1e-4, seed=0):
    """The leading eigenvalue mu of the outer map t -> t_rig(shape(t)) at ``state``
    (:func:`power_ratio`; the shape by the frozen-traction Newton from the solution for
    the state's own traction, the fixed point G(t_rig(state)), the start that moved by
    ``start`` max |t . tau| N(0, 1) per node).  mu = 1 makes the full problem's Jacobian
    singular (det J = det C_X det(I - G')).  Returns dict(mu, spread, distance)."""
    prob = ShapeProblem(state.mesh, state.delta, state.bond)
    tn0, tt0, *_ = rigid_traction_at_nodes(state.mesh, state.X, uniform_pressure)
    X0, *_ = prob.newton(state.X, tn0, tt0, floor=NEWTON_FLOOR)

    def G(tn, tt):
        X, *_ = prob.newton(X0, tn, tt, floor=NEWTON_FLOOR)
        a, b, *_ = rigid_traction_at_nodes(state.mesh, X, uniform_pressure)
        return a, b

    gn, gt = G(tn0, tt0)
    rng = np.random.default_rng(seed)
    h = start * np.max(np.abs(gt))
    begin = gn + h * rng.standard_normal(gn.shape), gt + h * rng.standard_normal(gt.shape)
    mu, spread, distance = power_ratio(G, (gn, gt), begin, iterations)
    return dict(mu=mu, spread=spread, distance=distance)


def scaled_frozen_jacobian(state):
    """The Jacobian of the frozen-traction equations (collocation and boundary rows) at
    ``state``, R^-1 J D with D the state scale (:func:`tether.steady.state.state_scale`)
    and R that scale on the collocation rows, 1 on the boundary rows; sparse, CSC."""
    prob = ShapeProblem(state.mesh, state.delta, state.bond)
    lay = prob.layout
    _, nodes, p = lay.split(state.X)
    _, jy, jp = se.rhs_and_jacobians(nodes, state.t_n, state.t_tau, p, state.bond)
    J = sp.vstack([collocation_jacobian(lay, jy, jp), prob.bc_matrix]).tocsc()
    xs = state_scale(lay, state.X)
    rs = np.concatenate([xs[:lay.n_colloc], np.ones(lay.size - lay.n_colloc)])
    return (sp.diags(1 / rs) @ J @ sp.diags(xs)).tocsc()


def extreme_singular_values(A, iterations=30, seeds=(0, 1)):
    """(smallest, largest) singular value of the square sparse matrix ``A``: inverse
    iteration on A^T A (one sparse LU) and power iteration on it, ``iterations`` steps
    each from normal random vectors (``seeds``)."""
    lu = spla.splu(sp.csc_matrix(A))
    v = np.random.default_rng(seeds[0]).standard_normal(A.shape[0])
    for _ in range(iterations):
        w = lu.solve(lu.solve(v), trans="T")
        lam = np.linalg.norm(w)
        v = w / lam
    u = np.random.default_rng(seeds[1]).standard_normal(A.shape[0])
    for _ in range(iterations):
        w = A.T @ (A @ u)
        big = np.linalg.norm(w)
        u = w / big
    return float(1 / np.sqrt(lam)), float(np.sqrt(big))


def frozen_smallest_singular_value(state, iterations=30):
    """dict(sigma_min, sigma_max) of :func:`scaled_frozen_jacobian` at ``state``."""
    small, big = extreme_singular_values(scaled_frozen_jacobian(state), iterations)
    return dict(sigma_min=small, sigma_max=big)


def predictor_errors(prev, state, true):
    """The secant and the aligned prediction from ``prev`` and ``state`` to ``true``'s Bo,
    against the converged ``true``: the largest error of each component at the nodes
    relative to its scale, of t_n and t_tau relative to max |t_tau|, and whether the
    frozen-traction Newton from the prediction converges ('newton'; where it does not,
    whether the frozen-traction homotopy from ``state`` does, 'homotopy')."""
    out = {}
    bo = true.bond
    for name, guess in (("secant", predict(state, prev, "bond", bo)),
                        ("aligned", aligned_predict(state, prev, "bond", bo))):
        ref = remesh_state(true, guess.breaks)
        lay = guess.layout
        scale = state_scale(lay, ref.X)
        nodes_err = lay.split(np.abs(guess.X - ref.X) / scale)[1].max(axis=(0, 1))
        t_scale = np.max(np.abs(ref.t_tau))
        res = dict(error={c: float(nodes_err[i]) for i, c in enumerate(se.COMPONENTS)},
                   t_n=float(np.max(np.abs(guess.t_n - ref.t_n)) / t_scale),
                   t_tau=float(np.max(np.abs(guess.t_tau - ref.t_tau)) / t_scale))
        prob = ShapeProblem(guess.mesh, state.delta, bo)
        try:
            prob.newton(guess.X, guess.t_n, guess.t_tau, max_iter=30)
            res["newton"] = "converged"
        except ConvergenceError as exc:
            res["newton"] = str(exc)
            try:
                frozen_homotopy(guess.mesh,
                                (state.delta, state.bond, state.X, state.t_n, state.t_tau),
                                (state.delta, bo, guess.t_n, guess.t_tau),
                                floor=NEWTON_FLOOR)
                res["homotopy"] = "converged"
            except ConvergenceError as exc2:
                res["homotopy"] = str(exc2)
        out[name] = res
    out["step"] = [float(prev.bond), float(state.bond), float(bo)]
    return out


def default_settings_trace(seed, prev, bo, max_panels):
    """The outer iteration of the default settings (with ``max_panels``, without the
    Newton-Krylov rescue) at ``bo`` from the secant prediction of ``seed`` and ``prev``,
    as the default continuation steps: its outcome ('converged' or the error), CPU
    seconds and the traction change, state change and U of every iteration."""
    settings = replace(SteadySettings(), max_panels=max_panels, newton_krylov=False)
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


def continue_through(state, prev, targets, settings, step=25.0, min_step=0.5,
                     max_step=50.0, easy_outer=30):
    """{Bo: state} at each of ``targets`` (increasing), continued from ``state`` (and the
    state before it, ``prev``) in Bo with ``settings`` and the aligned predictor."""
    out = {}
    for bo in targets:
        state, step, prev = walk(state, bo, "bond", settings, step, min_step, max_step, None,
                                 [], prev, predictor="aligned", easy_outer=easy_outer)
        out[bo] = state
    return out
