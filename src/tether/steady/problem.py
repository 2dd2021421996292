"""The frozen-traction problem: the collocation equations of the shape for a given
rigid-body traction, solved by a damped chord Newton (the inner solve of
:mod:`tether.steady.solve`), and the traction of a trial shape by the boundary integral.
"""
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .. import scene
from ..bie.rigid import PreconditionedResistance, ResistanceOperator, rigid_traction
from . import shape_equation as se
from .collocation import Layout, collocation_jacobian, collocation_residual
from .state import ConvergenceError, admissible, state_meridian, state_scale


class ShapeProblem:
    """Collocation equations of the shape for a frozen rigid traction."""

    def __init__(self, mesh, delta, bond):
        self.mesh = mesh
        self.layout = Layout(mesh, se.N_COMP, se.N_PARAM)
        self.area = scene.area(delta)
        self.volume = scene.VOLUME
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

    def newton(self, X, t_n, t_tau, tol=1e-12, max_iter=30, floor=None):
        """Damped Newton with chord steps; returns (X, iterations, final residual).

        The factorised Jacobian is kept between calls (the outer iteration changes only the
        traction, on which the Jacobian depends weakly) and reused while it contracts the
        residual by at least 4 per step; otherwise it is refactorised at the current point.

        ``floor``: also stop when a full step below ``floor`` (relative to the state scale)
        no longer halves the residual: the residual has reached its rounding floor (on thin
        tethers, tensions ~1e5 put it at ~5e-12, where steps of 1e-12 are rounding noise).
        """
        last_norm = np.inf
        lay = self.layout
        scale = state_scale(lay, X)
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
                if admissible(lay, Xn):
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
            if floor is not None and lam == 1.0 and step < floor and norm > 0.5 * last_norm:
                return X, it, norm
            last_norm = norm
        raise ConvergenceError(f"shape Newton: {max_iter} iterations, residual {norm:.2e}")


def frozen_homotopy(mesh, start, end, steps=8, min_fraction=1.0 / 64, tol=1e-12,
                    max_iter=30, floor=None):
    """The frozen-traction problem solved at ``end`` by continuation from ``start``.

    ``start`` = (delta, bond, X, t_n, t_tau) with X a solution of the frozen problem for
    that traction (a converged state); ``end`` = (delta, bond, t_n, t_tau).  Delta, Bo and
    the traction move linearly in lambda from 0 to 1, in ``steps`` equal steps halved on
    failure down to ``min_fraction``, each solved by :meth:`ShapeProblem.newton` from the
    previous one.  No boundary integral is involved.  This reaches the frozen problem's
    solution where Newton from a predicted shape does not: on long tethers the predictor
    misplaces the junctions (:mod:`tether.steady.features`) and the damped Newton stalls
    in a local minimum of its residual (the step (0.93, 850 -> 950): Newton from the
    aligned prediction fails, the homotopy from the state at 850 converges;
    ``studies/stall_diagnosis.py``).  ``floor``: as in
    :meth:`ShapeProblem.newton`.  Returns X; raises ConvergenceError.
    """
    d0, b0, X, tn0, tt0 = start
    d1, b1, tn1, tt1 = end
    lam, h = 0.0, 1.0 / steps
    while lam < 1.0:
        nxt = min(1.0, lam + h)
        problem = ShapeProblem(mesh, d0 + nxt * (d1 - d0), b0 + nxt * (b1 - b0))
        try:
            X, _, _ = problem.newton(X, tn0 + nxt * (tn1 - tn0), tt0 + nxt * (tt1 - tt0),
                                     tol=tol, max_iter=max_iter, floor=floor)
        except ConvergenceError:
            h *= 0.5
            if h < min_fraction:
                raise ConvergenceError(
                    f"frozen-traction homotopy: no solution beyond lambda = {lam:.3g}")
            continue
        lam = nxt
    return X


def rigid_traction_at_nodes(mesh, X, uniform_pressure=False, preconditioner=None):
    """t_rig . n and t_rig . tau at the collocation nodes, the drag and the operator.

    ``uniform_pressure``: fix the near-null compartment modes of thin necks by equal
    interior pressures (:func:`tether.bie.rigid.rigid_traction`).  ``preconditioner``: a
    :class:`~tether.bie.rigid.ResistanceOperator` of a nearby shape on this mesh; the
    resistance problem is then solved by preconditioned GMRES instead of a new LU
    (:class:`~tether.bie.rigid.PreconditionedResistance`)."""
    mer = state_meridian(mesh, X)
    op = ResistanceOperator(mer) if preconditioner is None else \
        PreconditionedResistance(mer, preconditioner)
    res = rigid_traction(mer, operator=op, uniform_pressure=uniform_pressure)
    psi = Layout(mesh, se.N_COMP, se.N_PARAM).split(X)[1][..., se.PSI]
    s, c = np.sin(psi), np.cos(psi)
    t_n = res.traction_r * s - res.traction_z * c
    t_tau = res.traction_r * c + res.traction_z * s
    return t_n, t_tau, res, op, mer

