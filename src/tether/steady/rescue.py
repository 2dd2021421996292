"""The rescue of the stationary solver: Newton-Krylov on the full problem.

When the frozen-traction Newton finds no solution, or the outer iteration on the traction
stalls, the coupled problem R(X) = C(X, t_rig(X)) = 0 (the traction recomputed by the
boundary integral for every trial shape) is solved by Newton-Krylov: LGMRES preconditioned
by the sparse LU of the frozen-traction Jacobian, unknowns scaled to O(1).
"""
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.optimize import NoConvergence, newton_krylov

from . import shape_equation as se
from .collocation import collocation_jacobian
from .problem import ShapeProblem, rigid_traction_at_nodes
from .state import ConvergenceError, admissible, state_scale

KRYLOV_VERBOSE = False
KRYLOV_INNER = 60


def newton_krylov_full(mesh, X, t_n, t_tau, delta, bond, max_iter=40,
                       uniform_pressure=False):
    """Newton-Krylov solve of the coupled problem C(X, t_rig(X)) = 0 on a fixed mesh.

    Returns (X, t_n, t_tau, residual evaluations, seconds) or raises ConvergenceError.
    """
    problem = ShapeProblem(mesh, delta, bond)
    lay = problem.layout
    evaluations = [0]
    # unknowns and residual rows scaled to O(1): components span r ~ 0.01 to gamma ~ 1e3,
    # and the finite-difference Jacobian products of GMRES need uniform relative steps
    xs = state_scale(lay, X)
    rs = np.concatenate([xs[:lay.n_colloc], np.ones(lay.size - lay.n_colloc)])

    def residual(Y):
        evaluations[0] += 1
        Xt = Y * xs
        if not admissible(lay, Xt):
            return np.full(lay.size, 1e6)
        tn, tt, *_ = rigid_traction_at_nodes(mesh, Xt, uniform_pressure)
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
    if not admissible(lay, Xs):
        raise ConvergenceError("Newton-Krylov on the full problem: inadmissible shape")
    tn, tt, *_ = rigid_traction_at_nodes(mesh, Xs, uniform_pressure)
    return Xs, tn, tt, evaluations[0], time.perf_counter() - t0


def rescue(mesh, X, t_n, t_tau, delta, bond, settings, krylov, failure, why, progress):
    """Newton-Krylov on the full problem after ``failure``; records it in ``krylov``.

    Returns (X, traction vector [t_n; t_tau]) or raises ConvergenceError naming both."""
    try:
        X, t_n_k, t_tau_k, nev, secs = newton_krylov_full(
            mesh, X, t_n, t_tau, delta, bond, settings.krylov_iterations,
            settings.uniform_pressure)
    except ConvergenceError as kexc:
        krylov["failure"] = str(kexc)[:200]
        raise ConvergenceError(f"{failure}; rescue by {kexc}") from kexc
    krylov.update(used=True, evaluations=nev, seconds=secs)
    if progress:
        progress(f"Bo {bond:g}: {why}; Newton-Krylov on the full problem converged ({nev} "
                 f"residuals, {secs:.1f} s)")
    return X, np.concatenate([t_n_k.ravel(), t_tau_k.ravel()])

