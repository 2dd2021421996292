r"""One stationary settling vesicle: the nonlocal shape equation solved directly.

A stationary axisymmetric vesicle translates rigidly, so its traction jump is
Df = U t_rig(S) + c n with t_rig the rigid-body traction of its own shape (unit velocity,
:mod:`tether.bie.rigid`; docs/theory.md).  The shape, the tension gamma(s), U, c and the
total meridian length L solve the first-order system of :mod:`tether.steady.shape_equation`
with A and V fixed.  Discretisation: Gauss-Legendre collocation
(:mod:`tether.steady.collocation`) on panels of the normalised arclength sigma = s / L, the
same panels and nodes on which the boundary integral computes t_rig.

Algorithm (one state):

1. inner Newton (:mod:`tether.steady.problem`): for t_rig frozen at the nodes, solve the
   collocation equations and the 11 boundary conditions (sparse LU, complex-step Jacobian);
2. outer iteration on the traction (:func:`outer_iteration`): t <- t_rig(shape(t)),
   accelerated by Anderson mixing (:mod:`tether.steady.anderson`, memory ``anderson``),
   until the relative change of t and of the state is below ``tol`` (from the step-0
   solution this takes a few iterations);
3. mesh adaptation (:mod:`tether.steady.mesh`): panels whose Legendre tails of psi, H or
   gamma exceed ``mesh_tol`` are split, pairs of over-resolved panels are merged, and 1-2
   are repeated.

Rescue (at most once per solve, :mod:`tether.steady.rescue`): when the frozen-traction
Newton of step 1 finds no solution (its Jacobian nearly singular: e.g. Delta = 0.8 near
Bo = 258, where the fixed point stalls although the family continues), or when the outer
iteration of step 2 stalls above its tolerance for ``max_outer`` iterations (the thinnest
tethers, r < 0.007), the full problem R(X) = C(X, t_rig(X)) = 0 is solved by
Newton-Krylov; steps 1-2 resume from its solution (first case) or step 3 follows (second
case).

Convergence is then checked independently of the solver's own equations
(:func:`independent_checks`): the membrane force of the final shape is recomputed by
spectral differentiation of r(s), z(s) (:mod:`tether.surface.membrane`), Df = -f_m + Bo z n
is built, and the single layer applied to it must return U e_z on S (``residual`` =
max |S Df - U e_z| / |U|).  The force balance U = -Bo V / D against the boundary-integral
drag D is a second check (``force_balance_error``).

Units: docs/theory.md (R0 = 1, kappa = eta = 1); the scene in :mod:`tether.scene`.
"""
import time
from dataclasses import dataclass, field

import numpy as np

from .. import scene
from ..bie.rigid import ResistanceOperator
from ..surface.membrane import traction_jump
from ..surface.meridian import Meridian
from . import shape_equation as se
from .anderson import Anderson
from .collocation import Layout
from .mesh import adapted_breaks, remesh_state
from .problem import ShapeProblem, frozen_homotopy, rigid_traction_at_nodes
from .rescue import rescue
from .seeds import spheroid_guess
from .state import ConvergenceError, ResolutionError, SteadySettings, SteadyState, \
    state_scale


@dataclass
class SolveLog:
    """What a solve records across its mesh levels (the ``info`` of the state)."""

    history: list = field(default_factory=list)
    outer_iterations: int = 0
    bie_seconds: float = 0.0
    newton_seconds: float = 0.0
    homotopies: int = 0
    krylov: dict = field(default_factory=lambda: dict(used=False, evaluations=0,
                                                      seconds=0.0, failure=""))

    def may_rescue(self, settings):
        """The rescue runs at most once per solve, and only if the settings allow it."""
        k = self.krylov
        return settings.newton_krylov and not (k["used"] or k["failure"])


def outer_iteration(mesh, X, t_n, t_tau, delta, bond, settings, record, progress=None,
                    anchor=None):
    """The fixed point t <- t_rig(shape(t)) on one mesh, with its two rescues.

    ``anchor``: a converged state on this mesh.  With ``settings.frozen_homotopy`` a
    frozen-traction Newton that fails is retried by continuation
    (:func:`tether.steady.problem.frozen_homotopy`) from the anchor (first iteration) or
    from the previous iterate and the traction it solved.

    Returns (X, traction vector [t_n; t_tau], rigid-traction result, operator, meridian,
    noise floor) of the converged iterate; the noise floor is the larger of the traction
    and state changes accepted above ``tol`` because they stagnated (0 otherwise).
    """
    problem = ShapeProblem(mesh, delta, bond)
    acc = Anderson(settings.anderson)
    tvec = np.concatenate([t_n.ravel(), t_tau.ravel()])
    last_change = 1.0
    level_start = (X.copy(), t_n.copy(), t_tau.copy())
    factorised = None
    # a solution of the frozen-traction problem and its (delta, bond, traction): the
    # converged state the step started from, then each iterate with the traction it was
    # solved for; a frozen Newton that fails is retried by homotopy from it
    frozen = None if anchor is None else (anchor.delta, anchor.bond, anchor.X, anchor.t_n,
                                          anchor.t_tau)
    dt = np.nan  # no traction change yet (a rescue on the last iteration leaves it so)
    for _ in range(settings.max_outer):
        record.outer_iterations += 1
        t0 = time.perf_counter()
        inner_tol, floor = _inner_tolerances(settings, last_change)
        try:
            X_new, its, nres = _frozen_solve(problem, X, tvec, frozen, delta, bond, settings,
                                             inner_tol, floor, record)
        except ConvergenceError as exc:
            # rescue 1: the frozen-traction problem has no nearby solution (nearly
            # singular): solve the full problem by Newton-Krylov from this level's
            # start, then go on
            if not record.may_rescue(settings):
                raise
            X, tvec = rescue(mesh, *level_start, delta, bond, settings, record.krylov,
                             str(exc), f"frozen-traction Newton failed ({exc})", progress)
            acc = Anderson(settings.anderson)
            last_change = 1.0
            frozen = None
            continue
        frozen = (delta, bond, X_new, *_traction_parts(mesh, tvec))
        t1 = time.perf_counter()
        tnew, rig, op, mer, factorised = _rigid_traction(mesh, X_new, settings, factorised)
        t2 = time.perf_counter()
        record.newton_seconds += t1 - t0
        record.bie_seconds += t2 - t1
        dt = np.max(np.abs(tnew - tvec)) / np.max(np.abs(tnew))
        dx = np.max(np.abs(X_new - X) / state_scale(problem.layout, X_new))
        X = X_new
        last_change = dt
        U = float(problem.layout.split(X)[2][se.P_U])
        _log_iteration(record, mesh, its, nres, dt, dx, U, delta, bond, progress)
        if _converged(record.history, dt, dx, U, _exact_inner(inner_tol, settings), settings):
            return X, tnew, rig, op, mer, _noise_floor(dt, dx, settings.tol)
        tvec = acc.step(tvec, tnew)
    return _rescue_stall(mesh, X, tvec, dt, delta, bond, settings, record, progress)


def _inner_tolerances(settings, last_change):
    """(tolerance, residual floor) of the next frozen-traction Newton, after an outer
    iteration that changed the traction by ``last_change``."""
    # inexact inner solves: no need to converge the shape far below the outer error
    inner_tol = max(settings.newton_tol, 1e-3 * last_change)
    if settings.rounding_floors and last_change < 1e2 * settings.tol:
        # in the noise band of the acceptance tests below the inner solve is exact:
        # on the thinnest tethers (r ~ 0.001) rounding keeps the traction change at
        # 1e-7 to 1e-6, 1e-3 of which would never count as exact
        inner_tol = min(inner_tol, 1e-2 * settings.tol)
    floor = 1e3 * settings.newton_tol if settings.rounding_floors else None
    return inner_tol, floor


def _exact_inner(inner_tol, settings):
    """Whether a frozen-traction Newton to ``inner_tol`` counts as exact: only an iterate
    solved exactly may be accepted."""
    return inner_tol <= (1e-2 * settings.tol if settings.rounding_floors
                         else settings.newton_tol * 1.0001)


def _converged(history, dt, dx, U, exact, settings):
    """Whether the outer iteration stops at the iterate with traction change ``dt``, state
    change ``dx`` and velocity ``U`` (the last row of ``history``); ``exact``: its inner
    solve was exact (:func:`_exact_inner`)."""
    # the state change stagnates at the rounding noise of very thin tethers (~1e-9 at
    # r ~ 0.007) and the traction change too (~1e-8 for r ~ 0.008): accept when both
    # have stopped decreasing over the last 6 iterations below 1e3 tol and 1e2 tol
    recent = [h["state_change"] for h in history[-6:]]
    recent_t = [h["traction_change"] for h in history[-6:]]
    stagnated = (len(recent) == 6 and dx < 1e3 * settings.tol
                 and min(recent[3:]) >= 0.5 * min(recent[:3]))
    stagnated_t = (len(recent_t) == 6 and dt < 1e2 * settings.tol
                   and min(recent_t[3:]) >= 0.5 * min(recent_t[:3]))
    # with rounding_floors also: U has settled to tol over the last three iterations
    # while both changes lie in their noise bands (on the thinnest tethers the
    # traction's ill-determined tube modes keep dt and dx in Q near the neck above
    # tol after U has settled)
    velocities = [h["velocity"] for h in history[-4:]]
    settled = (settings.rounding_floors and exact and len(velocities) == 4
               and dt < 1e2 * settings.tol and dx < 1e3 * settings.tol
               and np.ptp(velocities) <= settings.tol * abs(U))
    return settled or exact and (dt < settings.tol or stagnated_t) and (
        dx < settings.tol or stagnated)


def _noise_floor(dt, dx, tol):
    """The larger of the accepted changes that lie above ``tol`` (0 if neither does)."""
    return max(dx if dx >= tol else 0.0, dt if dt >= tol else 0.0)


def _traction_parts(mesh, tvec):
    """(t_n, t_tau) at the nodes of ``mesh`` from the traction vector [t_n; t_tau]."""
    Pn = mesh.n_panels * mesh.n
    return tvec[:Pn].reshape(mesh.nodes.shape), tvec[Pn:].reshape(mesh.nodes.shape)


def _frozen_solve(problem, X, tvec, frozen, delta, bond, settings, tol, floor, record):
    """The shape for the traction ``tvec`` held fixed: Newton from ``X``, else (with
    ``settings.frozen_homotopy``) the homotopy from ``frozen``.  Returns (X, Newton
    iterations, residual), (X, -1, nan) after a homotopy; raises the Newton's
    ConvergenceError if neither converges."""
    mesh = problem.mesh
    try:
        return problem.newton(X, *_traction_parts(mesh, tvec), tol=tol,
                              max_iter=settings.max_newton, floor=floor)
    except ConvergenceError:
        X_new = _homotopy(mesh, frozen, delta, bond, tvec, settings, tol, floor) \
            if frozen is not None and settings.frozen_homotopy else None
        if X_new is None:
            raise
        record.homotopies += 1
        return X_new, -1, np.nan


def _rigid_traction(mesh, X, settings, factorised):
    """(traction vector [t_n; t_tau], rigid-traction result, operator, meridian, the LU
    for the next resistance solves) of the shape X; ``factorised``: the LU of an earlier
    iterate on this mesh, or None (:func:`tether.steady.problem.rigid_traction_at_nodes`)."""
    t_n, t_tau, rig, op, mer = rigid_traction_at_nodes(mesh, X, settings.uniform_pressure,
                                                       factorised)
    if settings.reuse_factorisation:
        # this mesh's last LU preconditions the next resistance solves
        factorised = getattr(op, "fallback", None) or (
            op if isinstance(op, ResistanceOperator) else factorised)
    return np.concatenate([t_n.ravel(), t_tau.ravel()]), rig, op, mer, factorised


def _log_iteration(record, mesh, its, nres, dt, dx, U, delta, bond, progress):
    """Append the outer iteration to the history and report it."""
    record.history.append(dict(outer=record.outer_iterations, panels=mesh.n_panels,
                               newton=its, traction_change=dt, state_change=dx, velocity=U,
                               newton_residual=nres))
    if progress:
        progress(f"Bo {bond:g} Delta {delta:g}: iteration {record.outer_iterations}, "
                 f"panels {mesh.n_panels}, traction change {dt:.2e}, U {U:.8g}")


def _rescue_stall(mesh, X, tvec, dt, delta, bond, settings, record, progress):
    """After ``max_outer`` iterations without convergence (last traction change ``dt``):
    the full problem by Newton-Krylov from the last iterate, or ConvergenceError.  Returns
    what :func:`outer_iteration` returns, with a noise floor of 0."""
    change = f"last traction change {dt:.2e}" if np.isfinite(dt) else \
        "no traction change since the rescue"
    message = (f"stationary solver: no convergence at Delta={delta:g}, Bo={bond:g} "
               f"after {settings.max_outer} outer iterations ({change}); try a closer seed "
               "(smaller continuation step)")
    if not record.may_rescue(settings):
        raise ConvergenceError(message)
    # rescue 2: the fixed point on the traction stalls (on the thinnest tethers the
    # traction change stops decreasing at 1e-9-1e-8): solve the full problem by
    # Newton-Krylov from the current iterate, whose residual then certifies the state
    X, tvec = rescue(mesh, X, *_traction_parts(mesh, tvec), delta, bond, settings,
                     record.krylov, message, "outer iteration stalled", progress)
    _, _, rig, op, mer = rigid_traction_at_nodes(mesh, X, settings.uniform_pressure)
    return X, tvec, rig, op, mer, 0.0


def _homotopy(mesh, start, delta, bond, tvec, settings, tol, floor):
    """The frozen-traction problem for ``tvec`` by continuation from ``start`` (delta,
    bond, X, t_n, t_tau; X solves the frozen problem for that traction), or None."""
    try:
        return frozen_homotopy(mesh, start, (delta, bond, *_traction_parts(mesh, tvec)),
                               tol=tol, max_iter=settings.max_newton, floor=floor)
    except ConvergenceError:
        return None


def _start(delta, seed, settings):
    """Mesh, unknowns and traction to start from: the seed's, or the spheroid guess."""
    if seed is None:
        mesh, X = spheroid_guess(delta, settings)
        t_n, t_tau, *_ = rigid_traction_at_nodes(mesh, X, settings.uniform_pressure)
        return mesh, X, t_n, t_tau
    if seed.n != settings.n:
        raise ValueError(f"seed has {seed.n} nodes per panel, settings {settings.n}")
    if seed.mesh.n_panels > settings.max_panels:
        raise ResolutionError(f"the seed has {seed.mesh.n_panels} panels, more than "
                              f"max_panels={settings.max_panels}")
    return seed.mesh, seed.X.copy(), seed.t_n, seed.t_tau


def solve_state(delta, bond, seed=None, settings=None, progress=None):
    """The stationary state at (delta, bond), starting from ``seed`` (a SteadyState).

    Without a seed the Bo = 0 spheroid guess is used (good for small Bo only; use
    :func:`tether.steady.continuation.continuation` to reach large Bo).  Raises
    ConvergenceError or ResolutionError.
    """
    settings = settings or SteadySettings()
    scene.check_case(delta, bond)
    if settings.initial_panels > settings.max_panels:
        raise ValueError(f"max_panels={settings.max_panels} is below initial_panels="
                         f"{settings.initial_panels}")
    t_start = time.perf_counter()
    mesh, X, t_n, t_tau = _start(delta, seed, settings)
    anchor = seed.info.get("anchor") if seed is not None else None
    if anchor is not None and not np.array_equal(anchor.breaks, mesh.breaks):
        anchor = None
    record = SolveLog()
    remeshes = 0
    while True:
        X, tvec, rig, op, mer, stagnated_at = outer_iteration(
            mesh, X, t_n, t_tau, delta, bond, settings, record, progress, anchor)
        anchor = None                  # only the seed's mesh has it
        t_n, t_tau = _traction_parts(mesh, tvec)
        nodes = Layout(mesh, se.N_COMP, se.N_PARAM).split(X)[1]
        new_breaks = adapted_breaks(mesh, nodes, settings)
        if new_breaks is None:
            break
        if len(new_breaks) - 1 > settings.max_panels:
            raise ResolutionError(
                f"Delta={delta:g}, Bo={bond:g} needs more than max_panels="
                f"{settings.max_panels} panels to resolve the shape to mesh_tol="
                f"{settings.mesh_tol:g} (thinnest radius {np.min(nodes[..., se.R]):.3g})")
        remeshes += 1
        tmp = SteadyState(delta, bond, mesh.breaks, mesh.n, X, t_n, t_tau)
        tmp = remesh_state(tmp, new_breaks)
        mesh, X, t_n, t_tau = tmp.mesh, tmp.X, tmp.t_n, tmp.t_tau
        if remeshes > 40:
            raise ResolutionError("mesh adaptation does not settle (40 remeshings)")
    state = SteadyState(delta=delta, bond=bond, breaks=mesh.breaks, n=mesh.n, X=X,
                        t_n=t_n, t_tau=t_tau, drag=rig.drag)
    krylov = record.krylov
    state.info = dict(history=record.history, outer_iterations=record.outer_iterations,
                      remeshes=remeshes, bie_seconds=record.bie_seconds,
                      newton_seconds=record.newton_seconds, noise_floor=stagnated_at,
                      homotopies=record.homotopies,
                      krylov_used=krylov["used"], krylov_evaluations=krylov["evaluations"],
                      krylov_seconds=krylov["seconds"], krylov_failure=krylov["failure"],
                      traction_residual=rig.residual, compartments=rig.compartments,
                      pressure_correction=rig.pressure_correction,
                      wall_seconds=time.perf_counter() - t_start)
    state.info.update(independent_checks(state, op, mer))
    return state


def independent_checks(state, op=None, mer=None):
    """Residual of the full problem computed without the solver's own equations."""
    mer = state.meridian() if mer is None else mer
    op = ResistanceOperator(mer) if op is None else op
    nodes = state.nodes
    gamma = nodes[..., se.GAMMA]
    Df = traction_jump(mer, gamma, state.bond)
    u = op.S @ Df
    N = mer.n_nodes
    U = state.velocity
    scale = max(abs(U), 1e-300)
    res_r = np.max(np.abs(u[:N]))
    res_z = np.max(np.abs(u[N:] - U))
    U_fb = -state.bond * mer.volume() / state.drag if np.isfinite(state.drag) else np.nan
    positions = Meridian.from_nodes(mer.r, mer.z, validate=False)
    return dict(
        residual=float(max(res_r, res_z) / scale) if state.bond > 0 else float(
            max(res_r, res_z)),
        force_balance_velocity=float(U_fb),
        force_balance_error=float(abs(U - U_fb) / scale) if state.bond > 0 else float(
            abs(U - U_fb)),
        # from the node positions alone (spectral derivatives), not from the collocation
        # unknowns whose end values enforce A and V: an independent check
        area_rel_error=float(abs(positions.area() - state.area) / state.area),
        volume_rel_error=float(abs(positions.volume() - scene.VOLUME) / scene.VOLUME),
        n_nodes=int(mer.n_nodes))
