r"""Stationary settling vesicles: the nonlocal shape equation solved directly.

BRIEF.md section 4.  A stationary axisymmetric vesicle translates rigidly, so its
traction jump is Df = U t_rig(S) + c n with t_rig the rigid-body traction of its own shape
(unit velocity, :mod:`tether.rigid`).  The shape, the tension gamma(s), U, c and the total
meridian length L solve the first-order system of :mod:`tether.shape_equation` with A and
V fixed.  Discretisation: Gauss-Legendre collocation (:mod:`tether.collocation`) on
panels of the normalised arclength sigma = s / L, the same panels and nodes on which the
boundary integral computes t_rig.

Algorithm (one state):

1. inner Newton: for t_rig frozen at the nodes, solve the collocation equations and the
   11 boundary conditions (sparse LU, complex-step Jacobian);
2. outer iteration on the traction: t <- t_rig(shape(t)), accelerated by Anderson mixing
   (type II, memory ``anderson``), until the relative change of t and of the state is
   below ``tol`` (from the step-0 solution this takes a few iterations);
3. mesh adaptation: panels whose Legendre tails of psi, H or gamma exceed ``mesh_tol`` are
   split, pairs of over-resolved panels are merged, and 1-2 are repeated.

Rescue (at most once per solve): when the frozen-traction Newton of step 1 finds no
solution (its Jacobian nearly singular: e.g. Delta = 0.8 near Bo = 258, where the fixed
point stalls although the family continues), or when the outer iteration of step 2 stalls
above its tolerance for ``max_outer`` iterations (the thinnest tethers, r < 0.007), the
full problem R(X) = C(X, t_rig(X)) = 0 (traction recomputed by the boundary integral for
every trial shape) is solved by Newton-Krylov (LGMRES preconditioned by the sparse LU of
the frozen-traction Jacobian, unknowns scaled to O(1)); steps 1-2 resume from its solution
(first case) or step 3 follows (second case).

Convergence is then checked independently of the solver's own equations: the membrane
force of the final shape is recomputed by spectral differentiation of r(s), z(s)
(:mod:`tether.membrane`), Df = -f_m + Bo z n is built, and the single layer applied to it
must return U e_z on S (``residual`` = max |S Df - U e_z| / |U|).  The force balance
U = -Bo V / D against the boundary-integral drag D is a second check
(``force_balance_error``).

Units: BRIEF.md (R0 = 1, kappa = eta = 1).  Excess area Delta: A = 4 pi + Delta, V = 4 pi/3.
"""
import logging
import time
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.optimize import brentq

from . import shape_equation as se
from .collocation import Layout, Mesh, collocation_jacobian, collocation_residual
from ..surface.membrane import traction_jump
from ..surface.meridian import Meridian
from ..bie.quadrature import legendre_coefficients
from ..bie.rigid import ResistanceOperator, rigid_traction

log = logging.getLogger("tether.steady")

VOLUME = 4.0 * np.pi / 3.0
KRYLOV_VERBOSE = False
KRYLOV_INNER = 60


class ConvergenceError(RuntimeError):
    """The stationary solver did not converge; the message says where and why."""


class ResolutionError(RuntimeError):
    """The shape needs more panels than allowed (a tether too thin for the settings)."""


@dataclass
class SteadySettings:
    n: int = 16                 # Gauss-Legendre nodes per panel
    initial_panels: int = 12    # panels of the first (Bo = 0) mesh
    max_panels: int = 240       # refuse to refine beyond this
    max_panel_length: float = 0.125   # in sigma = s / L
    mesh_tol: float = 1e-10     # Legendre tail of psi, H, gamma relative to max(range, 1)
    tol: float = 1e-9           # outer iteration: relative change of traction and state
    #                             (the traction of the first-kind solve is noisy at ~1e-10)
    newton_tol: float = 1e-12   # inner Newton: max |dX| relative to the state scale
    max_outer: int = 80
    max_newton: int = 30
    anderson: int = 12
    newton_krylov: bool = True  # rescue by Newton-Krylov on the full problem
    krylov_iterations: int = 40


@dataclass
class SteadyState:
    """A stationary state on its collocation mesh (and its rigid-body traction)."""

    delta: float
    bond: float
    breaks: np.ndarray
    n: int
    X: np.ndarray               # collocation unknowns (see tether.collocation.Layout)
    t_n: np.ndarray             # rigid traction . n at the nodes (panels, n)
    t_tau: np.ndarray           # rigid traction . tau
    drag: float = np.nan
    info: dict = field(default_factory=dict)

    @property
    def mesh(self):
        return Mesh(self.breaks, self.n)

    @property
    def layout(self):
        return Layout(self.mesh, se.N_COMP, se.N_PARAM)

    def split(self):
        return self.layout.split(self.X)

    @property
    def ends(self):
        return self.split()[0]

    @property
    def nodes(self):
        return self.split()[1]

    @property
    def params(self):
        return self.split()[2]

    @property
    def velocity(self):
        return float(self.params[se.P_U])

    @property
    def length(self):
        return float(self.params[se.P_LEN])

    @property
    def pressure(self):
        return float(self.params[se.P_C])

    @property
    def area(self):
        return 4.0 * np.pi + self.delta

    def meridian(self):
        return state_meridian(self.mesh, self.X)

    def arclength(self):
        """Arclength s of the nodes from the front pole (panels, n)."""
        return self.mesh.nodes * self.length


def state_meridian(mesh, X):
    """The meridian (for the boundary integral) of a collocation state."""
    lay = Layout(mesh, se.N_COMP, se.N_PARAM)
    _, nodes, p = lay.split(X)
    half = 0.5 * mesh.h[:, None] * p[se.P_LEN]
    psi = nodes[..., se.PSI]
    return Meridian(r=nodes[..., se.R].copy(), z=nodes[..., se.Z].copy(),
                    dr=half * np.cos(psi), dz=half * np.sin(psi))


# ---------------------------------------------------------------------------- inner Newton
class ShapeProblem:
    """Collocation equations of the shape for a frozen rigid traction."""

    def __init__(self, mesh, delta, bond):
        self.mesh = mesh
        self.layout = Layout(mesh, se.N_COMP, se.N_PARAM)
        self.area = 4.0 * np.pi + delta
        self.volume = VOLUME
        self.bond = bond
        lay = self.layout
        rows, cols = [], []
        for row, end, comp, _ in se.boundary_jacobian_entries():
            rows.append(row)
            cols.append(lay.end_index(0 if end == 0 else mesh.n_panels, comp))
        self.bc_matrix = sp.csr_matrix((np.ones(len(rows)), (rows, cols)),
                                       shape=(len(rows), lay.size))

    def residual(self, X, t_n, t_tau):
        ends, nodes, p = self.layout.split(X)
        f = se.rhs(nodes, t_n, t_tau, p, self.bond)
        return np.concatenate([collocation_residual(self.layout, ends, nodes, f),
                               se.boundary_conditions(ends, self.area, self.volume)])

    def _factor(self, X, t_n, t_tau):
        ends, nodes, p = self.layout.split(X)
        _, jy, jp = se.rhs_and_jacobians(nodes, t_n, t_tau, p, self.bond)
        J = sp.vstack([collocation_jacobian(self.layout, jy, jp), self.bc_matrix]).tocsc()
        try:
            return spla.splu(J)
        except RuntimeError as exc:
            raise ConvergenceError(f"shape Newton: singular Jacobian ({exc})") from exc

    def newton(self, X, t_n, t_tau, tol=1e-12, max_iter=30):
        """Damped Newton with chord steps; returns (X, iterations, final residual).

        The factorised Jacobian is kept between calls (the outer iteration changes only the
        traction, on which the Jacobian depends weakly) and reused while it contracts the
        residual by at least 4 per step; otherwise it is refactorised at the current point.
        """
        lay = self.layout
        scale = _state_scale(lay, X)
        res = self.residual(X, t_n, t_tau)
        norm = np.max(np.abs(res))
        lu = getattr(self, "_lu", None)
        fresh = False
        for it in range(1, max_iter + 1):
            if lu is None:
                lu, fresh = self._factor(X, t_n, t_tau), True
            dX = lu.solve(-res)
            lam = 1.0
            while True:
                Xn = X + lam * dX
                nn = np.inf
                if _admissible(lay, Xn):
                    rn = self.residual(Xn, t_n, t_tau)
                    nn = np.max(np.abs(rn))
                if not fresh and not (np.isfinite(nn) and (nn < 0.25 * norm or nn < 1e-10)):
                    break                     # a chord step that does not contract enough
                if np.isfinite(nn) and (nn < norm or lam < 1e-3 or nn < 1e-10):
                    break
                lam *= 0.5
                if lam < 1e-4:
                    raise ConvergenceError(
                        f"shape Newton: no descent at iteration {it} (residual {norm:.2e})")
            if not fresh and not (np.isfinite(nn) and (nn < 0.25 * norm or nn < 1e-10)):
                lu = None                     # refactorise at X and redo this step
                continue
            X, res, norm = Xn, rn, nn
            step = np.max(np.abs(lam * dX) / scale)
            fresh = False
            self._lu = lu
            if step < tol and lam == 1.0:
                return X, it, norm
        raise ConvergenceError(f"shape Newton: {max_iter} iterations, residual {norm:.2e}")


def _state_scale(lay, X):
    ends, nodes, p = lay.split(X)
    comp_scale = np.maximum(np.max(np.abs(nodes), axis=(0, 1)), 1.0)
    e = np.broadcast_to(comp_scale, ends.shape)
    nd = np.broadcast_to(comp_scale, nodes.shape)
    return lay.join(e, nd, np.maximum(np.abs(p), 1.0))


def _admissible(lay, X):
    _, nodes, p = lay.split(X)
    return bool(np.all(np.isfinite(X)) and np.all(nodes[..., se.R] > 0) and p[se.P_LEN] > 0)


# ---------------------------------------------------------------------------- traction
def rigid_traction_at_nodes(mesh, X):
    """t_rig . n and t_rig . tau at the collocation nodes, the drag and the operator."""
    mer = state_meridian(mesh, X)
    op = ResistanceOperator(mer)
    res = rigid_traction(mer, operator=op)
    psi = Layout(mesh, se.N_COMP, se.N_PARAM).split(X)[1][..., se.PSI]
    s, c = np.sin(psi), np.cos(psi)
    t_n = res.traction_r * s - res.traction_z * c
    t_tau = res.traction_r * c + res.traction_z * s
    return t_n, t_tau, res, op, mer


class Anderson:
    """Anderson mixing (type II) for the fixed point x = g(x)."""

    def __init__(self, memory):
        self.memory = memory
        self.dx, self.df = [], []
        self.x_prev = self.f_prev = None

    def step(self, x, gx):
        f = gx - x
        if self.memory == 0:
            return gx
        if self.x_prev is not None:
            self.dx.append(x - self.x_prev)
            self.df.append(f - self.f_prev)
            if len(self.dx) > self.memory:
                self.dx.pop(0)
                self.df.pop(0)
        self.x_prev, self.f_prev = x.copy(), f.copy()
        if not self.dx:
            return gx
        dF = np.column_stack(self.df)
        dX = np.column_stack(self.dx)
        gamma, *_ = np.linalg.lstsq(dF, f, rcond=1e-12)
        return x + f - (dX + dF) @ gamma


# ---------------------------------------------------------------------------- meshes
def _tails(mesh, nodes, scales=None):
    """Legendre tails of psi, H, gamma per panel relative to max(range, 1), max over the three."""
    out = np.zeros(mesh.n_panels)
    for i, comp in enumerate((se.PSI, se.H, se.GAMMA)):
        v = nodes[..., comp]
        scale = max(np.ptp(v), 1.0) if scales is None else scales[i]
        c = legendre_coefficients(v)
        out = np.maximum(out, np.max(np.abs(c[:, -2:]), axis=1) / scale)
    return out


def _merged_tail(mesh, nodes, k, scales):
    """Tail of the panel that would replace panels k and k+1."""
    merged = Mesh(np.array([mesh.breaks[k], mesh.breaks[k + 2]]), mesh.n)
    pair = Mesh(mesh.breaks[k:k + 3], mesh.n)
    vals = interpolate_nodes(pair, nodes[k:k + 2], merged)
    return _tails(merged, vals, scales)[0]


def adapted_breaks(mesh, nodes, settings):
    """New panel breaks, or None if the mesh resolves the state.

    Panels whose tail exceeds ``mesh_tol`` (or longer than ``max_panel_length``) are
    split in two; two neighbours are merged when the merged panel's tail would stay below
    mesh_tol / 100 (the factor 100 is the hysteresis that stops split/merge cycles).
    """
    scales = [max(np.ptp(nodes[..., c]), 1.0) for c in (se.PSI, se.H, se.GAMMA)]
    tails = _tails(mesh, nodes, scales)
    h = mesh.h
    split = (tails > settings.mesh_tol) | (h > settings.max_panel_length * (1 + 1e-12))
    breaks = mesh.breaks
    new = [breaks[0]]
    k = 0
    changed = False
    P = mesh.n_panels
    while k < P:
        if split[k]:
            new += [0.5 * (breaks[k] + breaks[k + 1]), breaks[k + 1]]
            changed = True
            k += 1
        elif (k + 1 < P and not split[k + 1]
              and max(tails[k], tails[k + 1]) < 1e-3 * settings.mesh_tol
              and breaks[k + 2] - breaks[k] <= settings.max_panel_length
              and _merged_tail(mesh, nodes, k, scales) < 1e-2 * settings.mesh_tol):
            new.append(breaks[k + 2])
            changed = True
            k += 2
        else:
            new.append(breaks[k + 1])
            k += 1
    if not changed:
        return None
    return np.array(new)


def interpolate_nodes(mesh, values, new_mesh):
    """Panel-wise Lagrange interpolation of node values (panels, n, ...) to a new mesh."""
    return mesh.interpolate(values, new_mesh.nodes)


def remesh_state(state, new_breaks):
    """Transfer a state (and its traction) to new panel breaks."""
    mesh = state.mesh
    new_mesh = Mesh(np.asarray(new_breaks, dtype=float), state.n)
    ends, nodes, p = state.split()
    new_nodes = interpolate_nodes(mesh, nodes, new_mesh)
    # panel-end values: kept where a break survives (they are collocation unknowns),
    # else the nodes' polynomial at the new break
    new_ends = mesh.interpolate(nodes, new_mesh.breaks)
    old = np.searchsorted(mesh.breaks, new_mesh.breaks)
    old = np.minimum(old, mesh.n_panels)
    kept = mesh.breaks[old] == new_mesh.breaks
    new_ends[kept] = ends[old[kept]]
    lay = Layout(new_mesh, se.N_COMP, se.N_PARAM)
    X = lay.join(new_ends, new_nodes, p)
    t_n = interpolate_nodes(mesh, state.t_n[..., None], new_mesh)[..., 0]
    t_tau = interpolate_nodes(mesh, state.t_tau[..., None], new_mesh)[..., 0]
    return replace(state, breaks=new_mesh.breaks, X=X, t_n=t_n, t_tau=t_tau)


# ---------------------------------------------------------------------------- seeds
def prolate_axes(area, volume=VOLUME):
    """Semi-axes (a, b), a >= b, of the prolate spheroid with this area and volume."""
    ab2 = 3.0 * volume / (4.0 * np.pi)

    def excess(a):
        b = np.sqrt(ab2 / a)
        e = np.sqrt(max(1.0 - b * b / (a * a), 0.0))
        if e < 1e-8:
            return 4.0 * np.pi * b * b - area
        return 2.0 * np.pi * b * b * (1.0 + a / (b * e) * np.arcsin(e)) - area

    a0 = ab2 ** (1.0 / 3.0)
    if excess(a0 * (1 + 1e-9)) >= 0:
        return a0, a0
    a = brentq(excess, a0 * (1 + 1e-9), 200.0 * a0, xtol=1e-15)
    return a, np.sqrt(ab2 / a)


def _spheroid_profile(a, b, sigma):
    """State values of the spheroid (semi-axes a along z, b) at normalised arclength."""
    th = np.linspace(0.0, np.pi, 40001)
    rt, zt = b * np.cos(th), a * np.sin(th)
    speed = np.hypot(rt, zt)
    w = np.diff(th)
    s = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * w)])
    r, z = b * np.sin(th), a * (1.0 - np.cos(th))
    psi = np.arctan2(zt, rt)
    cm = a * b / (a * a * np.sin(th) ** 2 + b * b * np.cos(th) ** 2) ** 1.5
    cphi = np.where(r > 1e-12, np.sin(psi) / np.maximum(r, 1e-300), cm)
    Hm = -0.5 * (cm + cphi)
    Qv = r * np.gradient(Hm, s)
    da = 2 * np.pi * r * speed
    dv = np.pi * r * r * zt
    ar = np.concatenate([[0.0], np.cumsum(0.5 * (da[1:] + da[:-1]) * w)])
    vv = np.concatenate([[0.0], np.cumsum(0.5 * (dv[1:] + dv[:-1]) * w)])
    L = s[-1]
    out = np.zeros(np.shape(sigma) + (se.N_COMP,))
    for i, arr in enumerate((r, z, psi, Hm, Qv, np.zeros_like(r), ar, vv)):
        out[..., i] = np.interp(np.asarray(sigma) * L, s, arr)
    return out, L


def spheroid_guess(delta, settings):
    """Collocation state of the prolate spheroid with the vesicle's A and V."""
    mesh = Mesh(np.linspace(0.0, 1.0, settings.initial_panels + 1), settings.n)
    a, b = prolate_axes(4.0 * np.pi + delta)
    ends, L = _spheroid_profile(a, b, mesh.breaks)
    nodes, _ = _spheroid_profile(a, b, mesh.nodes)
    lay = Layout(mesh, se.N_COMP, se.N_PARAM)
    X = lay.join(ends, nodes, np.array([L, 0.0, 0.0]))
    return mesh, X


def _check_inputs(delta, bond):
    for name, v in (("delta", delta), ("bond", bond)):
        if not np.isfinite(v):
            raise ValueError(f"{name} must be a finite number, got {v!r}")
    if delta <= 0:
        raise ValueError(f"delta (excess area) must be > 0, got {delta} (Delta = 0 is a "
                         "sphere, which cannot deform)")
    if bond < 0:
        raise ValueError(f"bond (Bond number) must be >= 0, got {bond}")


# ---------------------------------------------------------------------------- full Newton
def newton_krylov_full(mesh, X, t_n, t_tau, delta, bond, max_iter=40):
    """Newton-Krylov solve of the coupled problem C(X, t_rig(X)) = 0 on a fixed mesh.

    Returns (X, t_n, t_tau, residual evaluations, seconds) or raises ConvergenceError.
    """
    from scipy.optimize import newton_krylov
    from scipy.optimize import NoConvergence

    problem = ShapeProblem(mesh, delta, bond)
    lay = problem.layout
    evaluations = [0]
    # unknowns and residual rows scaled to O(1): components span r ~ 0.01 to gamma ~ 1e3,
    # and the finite-difference Jacobian products of GMRES need uniform relative steps
    xs = _state_scale(lay, X)
    rs = np.concatenate([xs[:lay.n_colloc], np.ones(lay.size - lay.n_colloc)])

    def residual(Y):
        evaluations[0] += 1
        Xt = Y * xs
        if not _admissible(lay, Xt):
            return np.full(lay.size, 1e6)
        tn, tt, *_ = rigid_traction_at_nodes(mesh, Xt)
        return problem.residual(Xt, tn, tt) / rs

    ends, nodes, p = lay.split(X)
    _, jy, jp = se.rhs_and_jacobians(nodes, t_n, t_tau, p, bond)
    J = sp.vstack([collocation_jacobian(lay, jy, jp), problem.bc_matrix]).tocsc()
    try:
        lu = spla.splu(J)
    except RuntimeError as exc:
        raise ConvergenceError(f"Newton-Krylov: singular preconditioner ({exc})") from exc
    M = spla.LinearOperator(J.shape, matvec=lambda v: lu.solve(v * rs) / xs)
    t0 = time.perf_counter()
    try:
        with np.errstate(all="ignore"):
            Ys = newton_krylov(residual, X / xs, inner_M=M, f_tol=1e-11, rdiff=1e-7,
                               method="lgmres", inner_maxiter=KRYLOV_INNER, maxiter=max_iter,
                               verbose=KRYLOV_VERBOSE)
    except NoConvergence as exc:
        # (scipy's message is the whole last iterate: say what happened instead)
        raise ConvergenceError(f"Newton-Krylov on the full problem: no convergence in "
                               f"{max_iter} iterations") from exc
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ConvergenceError(f"Newton-Krylov on the full problem: {exc}"[:300]) from exc
    Xs = Ys * xs
    if not _admissible(lay, Xs):
        raise ConvergenceError("Newton-Krylov on the full problem: inadmissible shape")
    tn, tt, *_ = rigid_traction_at_nodes(mesh, Xs)
    return Xs, tn, tt, evaluations[0], time.perf_counter() - t0


def _rescue(mesh, X, t_n, t_tau, delta, bond, settings, krylov, failure, why, progress):
    """Newton-Krylov on the full problem after ``failure``; records it in ``krylov``.

    Returns (X, traction vector [t_n; t_tau]) or raises ConvergenceError naming both."""
    try:
        X, t_n_k, t_tau_k, nev, secs = newton_krylov_full(
            mesh, X, t_n, t_tau, delta, bond, settings.krylov_iterations)
    except ConvergenceError as kexc:
        krylov["failure"] = str(kexc)[:200]
        raise ConvergenceError(f"{failure}; rescue by {kexc}") from kexc
    krylov.update(used=True, evaluations=nev, seconds=secs)
    if progress:
        progress(f"Bo {bond:g}: {why}; Newton-Krylov on the full problem converged ({nev} "
                 f"residuals, {secs:.1f} s)")
    return X, np.concatenate([t_n_k.ravel(), t_tau_k.ravel()])


# ---------------------------------------------------------------------------- one state
def solve_state(delta, bond, seed=None, settings=None, progress=None):
    """The stationary state at (delta, bond), starting from ``seed`` (a SteadyState).

    Without a seed the Bo = 0 spheroid guess is used (good for small Bo only; use
    :func:`continuation` to reach large Bo).  Raises ConvergenceError or ResolutionError.
    """
    settings = settings or SteadySettings()
    _check_inputs(delta, bond)
    if settings.initial_panels > settings.max_panels:
        raise ValueError(f"max_panels={settings.max_panels} is below initial_panels="
                         f"{settings.initial_panels}")
    t_start = time.perf_counter()
    if seed is None:
        mesh, X = spheroid_guess(delta, settings)
        t_n = t_tau = None
    else:
        if seed.n != settings.n:
            raise ValueError(f"seed has {seed.n} nodes per panel, settings {settings.n}")
        mesh, X, t_n, t_tau = seed.mesh, seed.X.copy(), seed.t_n, seed.t_tau
        if mesh.n_panels > settings.max_panels:
            raise ResolutionError(f"the seed has {mesh.n_panels} panels, more than "
                                  f"max_panels={settings.max_panels}")
    if t_n is None:
        t_n, t_tau, *_ = rigid_traction_at_nodes(mesh, X)
    history = []
    bie_seconds = newton_seconds = 0.0
    krylov = dict(used=False, evaluations=0, seconds=0.0, failure="")
    remeshes = 0
    total_outer = 0
    while True:
        problem = ShapeProblem(mesh, delta, bond)
        acc = Anderson(settings.anderson)
        tvec = np.concatenate([t_n.ravel(), t_tau.ravel()])
        Pn = mesh.n_panels * mesh.n
        converged = False
        last_change = 1.0
        stagnated_at = 0.0
        level_start = (X.copy(), t_n.copy(), t_tau.copy())
        for outer in range(settings.max_outer):
            total_outer += 1
            t0 = time.perf_counter()
            # inexact inner solves: no need to converge the shape far below the outer error
            inner_tol = max(settings.newton_tol, 1e-3 * last_change)
            try:
                X_new, its, nres = problem.newton(X, tvec[:Pn].reshape(mesh.nodes.shape),
                                                  tvec[Pn:].reshape(mesh.nodes.shape),
                                                  tol=inner_tol, max_iter=settings.max_newton)
            except ConvergenceError as exc:
                # the frozen-traction problem has no nearby solution (nearly singular): solve
                # the full problem by Newton-Krylov from this level's start, then go on
                if krylov["used"] or krylov["failure"] or not settings.newton_krylov:
                    raise
                X, tvec = _rescue(mesh, *level_start, delta, bond, settings, krylov, str(exc),
                                  f"frozen-traction Newton failed ({exc})", progress)
                acc = Anderson(settings.anderson)
                last_change = 1.0
                continue
            t1 = time.perf_counter()
            t_n_new, t_tau_new, rig, op, mer = rigid_traction_at_nodes(mesh, X_new)
            t2 = time.perf_counter()
            newton_seconds += t1 - t0
            bie_seconds += t2 - t1
            tnew = np.concatenate([t_n_new.ravel(), t_tau_new.ravel()])
            dt = np.max(np.abs(tnew - tvec)) / np.max(np.abs(tnew))
            dx = np.max(np.abs(X_new - X) / _state_scale(problem.layout, X_new))
            X = X_new
            last_change = dt
            U = float(problem.layout.split(X)[2][se.P_U])
            history.append(dict(outer=total_outer, panels=mesh.n_panels, newton=its,
                                traction_change=dt, state_change=dx, velocity=U,
                                newton_residual=nres))
            if progress:
                progress(f"Bo {bond:g} Delta {delta:g}: iteration {total_outer}, panels "
                         f"{mesh.n_panels}, traction change {dt:.2e}, U {U:.8g}")
            exact_inner = inner_tol <= settings.newton_tol * 1.0001
            # the state change stagnates at the rounding noise of very thin tethers (~1e-9 at
            # r ~ 0.007)
            # (and the traction change too, at ~1e-8 for r ~ 0.008): accept when both have
            # stopped decreasing over the last 6 iterations below 1e3 tol and 1e2 tol
            recent = [h["state_change"] for h in history[-6:]]
            recent_t = [h["traction_change"] for h in history[-6:]]
            stagnated = (len(recent) == 6 and dx < 1e3 * settings.tol
                         and min(recent[3:]) >= 0.5 * min(recent[:3]))
            stagnated_t = (len(recent_t) == 6 and dt < 1e2 * settings.tol
                           and min(recent_t[3:]) >= 0.5 * min(recent_t[:3]))
            if exact_inner and (dt < settings.tol or stagnated_t) and (
                    dx < settings.tol or stagnated):
                tvec = tnew
                converged = True
                stagnated_at = max(dx if dx >= settings.tol else 0.0,
                                   dt if dt >= settings.tol else 0.0)
                break
            tvec = acc.step(tvec, tnew)
        if not converged:
            message = (f"stationary solver: no convergence at Delta={delta:g}, Bo={bond:g} "
                       f"after {settings.max_outer} outer iterations (last traction change "
                       f"{dt:.2e}); try a closer seed (smaller continuation step)")
            if krylov["used"] or krylov["failure"] or not settings.newton_krylov:
                raise ConvergenceError(message)
            # the fixed point on the traction stalls (on the thinnest tethers the traction
            # change stops decreasing at 1e-9-1e-8): solve the full problem by Newton-Krylov
            # from the current iterate, whose residual then certifies the state
            t_cur = tvec[:Pn].reshape(mesh.nodes.shape), tvec[Pn:].reshape(mesh.nodes.shape)
            X, tvec = _rescue(mesh, X, *t_cur, delta, bond, settings, krylov, message,
                              "outer iteration stalled", progress)
            _, _, rig, op, mer = rigid_traction_at_nodes(mesh, X)
            converged = True
        t_n, t_tau = tvec[:Pn].reshape(mesh.nodes.shape), tvec[Pn:].reshape(mesh.nodes.shape)
        nodes = problem.layout.split(X)[1]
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
    state.info = dict(history=history, outer_iterations=total_outer, remeshes=remeshes,
                      bie_seconds=bie_seconds, newton_seconds=newton_seconds,
                      noise_floor=stagnated_at,
                      krylov_used=krylov["used"], krylov_evaluations=krylov["evaluations"],
                      krylov_seconds=krylov["seconds"], krylov_failure=krylov["failure"],
                      traction_residual=rig.residual,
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
        volume_rel_error=float(abs(positions.volume() - VOLUME) / VOLUME),
        n_nodes=int(mer.n_nodes))


# ---------------------------------------------------------------------------- continuation
class ContinuationError(ConvergenceError):
    """Continuation stalled: the step fell below the minimum (a fold, or solver failure)."""

    def __init__(self, message, last_state=None):
        super().__init__(message)
        self.last_state = last_state


def _predict(state, prev, which, nxt):
    """Secant predictor: extrapolate shape and traction of ``state`` (and the previous state
    on the path, ``prev``) to the parameter value ``nxt``.  Returns a seed state."""
    if prev is None:
        return state
    cur, old = getattr(state, which), getattr(prev, which)
    if abs(cur - old) < 1e-14:
        return state
    p = prev if np.array_equal(prev.breaks, state.breaks) else remesh_state(prev,
                                                                             state.breaks)
    f = (nxt - cur) / (cur - old)
    guess = replace(state, X=state.X + f * (state.X - p.X),
                    t_n=state.t_n + f * (state.t_n - p.t_n),
                    t_tau=state.t_tau + f * (state.t_tau - p.t_tau), info={})
    lay = guess.layout
    if not _admissible(lay, guess.X):
        return state
    return guess


class BranchJump(ConvergenceError):
    """A continuation step converged to a state off the followed branch."""


def _check_same_branch(state, prev, guess, new, which, nxt):
    """Reject a step whose velocity leaves the predicted path of the branch.

    Along a branch U(Bo) is smooth: with a secant predictor (previous state known) the
    new U must agree with the prediction to 1 %, with the seed alone (U roughly
    proportional to Bo) to 3 %, and from Bo = 0 with the sphere's -(2/9) Bo to 6 %.  Big
    steps otherwise converge, now and then, to another family (a vesicle at Delta = 0.8 that
    jumped from the prolate branch to one with an invaginated rear at Bo = 62.5 settled
    7 % slower than predicted).
    """
    U = new.velocity
    if which == "bond":
        if prev is not None and guess is not state:
            ref, tol = guess.velocity, 0.01
        elif state.bond > 0:
            ref, tol = state.velocity * nxt / state.bond, 0.03
        else:
            ref, tol = -2.0 / 9.0 * nxt, 0.06
    else:
        ref = guess.velocity if (prev is not None and guess is not state) else state.velocity
        tol = 0.01 if guess is not state else 0.03
    if abs(ref) > 0 and abs(U - ref) > tol * abs(ref):
        raise BranchJump(
            f"step to {which}={nxt:g} left the branch: U = {U:.6g} against the predicted "
            f"{ref:.6g} ({abs(U / ref - 1):.1%} > {tol:.0%})")


def _walk(state, target, which, settings, step, min_step, max_step, progress, path,
          prev=None):
    """Continue ``state`` in one parameter ('bond' or 'delta') up or down to ``target``.

    Uses a secant predictor from ``prev`` (the state before ``state`` on the path, same
    other parameter) when available.  Returns (state, step, prev)."""
    current = getattr(state, which)
    if prev is not None and abs(getattr(prev, "delta" if which == "bond" else "bond")
                                - getattr(state, "delta" if which == "bond" else "bond")) > 1e-12:
        prev = None
    while abs(target - current) > 1e-12 * max(1.0, abs(target)):
        direction = np.sign(target - current)
        nxt = current + direction * min(step, abs(target - current))
        delta = nxt if which == "delta" else state.delta
        bond = nxt if which == "bond" else state.bond
        guess = _predict(state, prev, which, nxt)
        try:
            new = solve_state(delta, bond, seed=guess, settings=settings)
            _check_same_branch(state, prev, guess, new, which, nxt)
        except (ConvergenceError, ResolutionError) as exc:
            if isinstance(exc, ResolutionError):
                raise
            step *= 0.5
            if progress:
                progress(f"  step to {which}={nxt:g} failed ({exc}); halving to {step:g}")
            if step < min_step:
                raise ContinuationError(
                    f"continuation in {which} stalled at {which}={current:g} (Delta="
                    f"{state.delta:g}, Bo={state.bond:g}): no convergence with steps down to "
                    f"{min_step:g}. Either the family ends here (a fold: no stationary state "
                    "beyond) or the solver fails; the last converged state is kept.",
                    last_state=state) from exc
            continue
        info = new.info
        path.append(dict(delta=new.delta, bo=new.bond, seconds=info["wall_seconds"],
                         outer_iterations=info["outer_iterations"],
                         panels=new.mesh.n_panels, velocity=new.velocity))
        if progress:
            progress(f"Delta {new.delta:.6g} Bo {new.bond:.6g}: U = {new.velocity:.10g}, "
                     f"{info['outer_iterations']} outer iterations, {new.mesh.n_panels} "
                     f"panels, residual {info['residual']:.1e}, {info['wall_seconds']:.2f} s")
        prev = state
        state, current = new, nxt
        if info["outer_iterations"] <= 14:
            step = min(step * 1.5, max_step)
    return state, step, prev


def continuation(delta, bond, seed=None, settings=None, bond_step=20.0, delta_step=0.05,
                 min_bond_step=0.5, max_bond_step=40.0, progress=None):
    """The stationary state at (delta, bond) reached by continuation.

    From ``seed`` (a SteadyState) if given: first in Delta at the seed's Bo, then in Bo.
    Without a seed: the Bo = 0 (Helfrich) state at ``delta`` from a spheroid guess, then
    steps in Bo.  Steps are halved on failure and grow by 1.5 after easy successes.
    Returns (state, path) with path a list of dicts (delta, bo, seconds, ...).
    """
    settings = settings or SteadySettings()
    _check_inputs(delta, bond)
    path = []
    prev = None
    if seed is None:
        state = solve_state(delta, 0.0, settings=settings)
        path.append(dict(delta=delta, bo=0.0, seconds=state.info["wall_seconds"],
                         outer_iterations=state.info["outer_iterations"],
                         panels=state.mesh.n_panels, velocity=state.velocity))
        if progress:
            progress(f"Delta {delta:g} Bo 0: Helfrich state, {state.mesh.n_panels} panels, "
                     f"{state.info['wall_seconds']:.2f} s")
    else:
        state = seed
        prev = seed.info.get("previous")
        if abs(seed.delta - delta) > 1e-12:
            state, _, prev = _walk(state, delta, "delta", settings, delta_step,
                                   delta_step / 64, 4 * delta_step, progress, path, prev)
    if abs(state.bond - bond) > 1e-12 * max(1.0, bond) or not path:
        if abs(state.bond - bond) <= 1e-12 * max(1.0, bond):
            # same parameters as the seed: re-solve with these settings (fresh checks)
            state = solve_state(delta, bond, seed=state, settings=settings)
            path.append(dict(delta=delta, bo=bond, seconds=state.info["wall_seconds"],
                             outer_iterations=state.info["outer_iterations"],
                             panels=state.mesh.n_panels, velocity=state.velocity))
        else:
            state, _, prev = _walk(state, bond, "bond", settings, bond_step, min_bond_step,
                                   max_bond_step, progress, path, prev)
    if prev is not None and abs(prev.delta - state.delta) < 1e-12 and prev.bond != state.bond:
        # kept for the secant predictor of whoever continues from this state
        state.info["previous"] = remesh_state(prev, state.breaks)
    return state, path
