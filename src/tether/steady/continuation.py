"""Continuation of stationary states in Bo and Delta: secant predictor (pointwise in the
normalised arclength, or with the tether's layers aligned first), step control, and a
guard against steps that converge to another branch."""
from dataclasses import replace

import numpy as np
from scipy.interpolate import PchipInterpolator

from .. import scene
from .features import feature_points
from .mesh import remesh_state
from .solve import solve_state
from .state import ConvergenceError, SteadySettings, admissible


class ContinuationError(ConvergenceError):
    """Continuation stalled: the step fell below the minimum (a fold, or solver failure)."""

    def __init__(self, message, last_state=None):
        super().__init__(message)
        self.last_state = last_state


def predict(state, prev, which, nxt):
    """Secant predictor: extrapolate shape and traction of ``state`` (and the previous state
    on the path, ``prev``) to the parameter value ``nxt``.  Returns a seed state, whose
    ``info["anchor"]`` is ``state`` (the frozen-traction homotopy of
    :func:`tether.steady.problem.frozen_homotopy` starts from it) and whose
    ``info["extrapolated"]`` says whether it was extrapolated (or is ``state`` again)."""
    anchored = replace(state, info=dict(anchor=state, extrapolated=False))
    if prev is None:
        return anchored
    cur, old = getattr(state, which), getattr(prev, which)
    if abs(cur - old) < 1e-14:
        return anchored
    p = prev if np.array_equal(prev.breaks, state.breaks) else remesh_state(prev,
                                                                             state.breaks)
    f = (nxt - cur) / (cur - old)
    guess = replace(state, X=state.X + f * (state.X - p.X),
                    t_n=state.t_n + f * (state.t_n - p.t_n),
                    t_tau=state.t_tau + f * (state.t_tau - p.t_tau),
                    info=dict(anchor=state, extrapolated=True))
    lay = guess.layout
    if not admissible(lay, guess.X):
        return anchored
    return guess


PREDICTORS = ("secant", "aligned")


def aligned_predict(state, prev, which, nxt, prev2=None):
    """Secant predictor with the feature points aligned (:mod:`tether.steady.features`).

    The feature points' sigma are extrapolated to ``nxt``; a monotone cubic map of sigma
    (PCHIP through the feature points) carries the predicted state's sigma to the matching
    points of ``state`` and of ``prev``, and shape and traction are extrapolated there, so
    that the tether's junctions move with the features instead of being smeared across
    them.  With ``prev2`` (the state before ``prev``) the extrapolation is quadratic
    (Lagrange through the three states).  Falls back to :func:`predict` when
    the states do not have the same features or the extrapolated ones would cross.
    """
    if prev is None or abs(getattr(state, which) - getattr(prev, which)) < 1e-14:
        return predict(state, prev, which, nxt)
    chain = [state, prev]
    if prev2 is not None and abs(getattr(prev2, which) - getattr(prev, which)) > 1e-14:
        chain.append(prev2)
    feats = [feature_points(st) for st in chain]
    if len(feats) == 3 and len(feats[2]) != len(feats[0]):
        chain, feats = chain[:2], feats[:2]
    if len(feats[0]) < 4 or len(feats[1]) != len(feats[0]):
        return predict(state, prev, which, nxt)
    p = np.array([getattr(st, which) for st in chain])
    # Lagrange weights of the extrapolation to nxt through the chain's parameter values
    w = np.array([np.prod([(nxt - p[j]) / (p[i] - p[j]) for j in range(len(p)) if j != i])
                  for i in range(len(p))])
    fn = sum(wi * fi for wi, fi in zip(w, feats))
    if np.any(np.diff(fn) <= 0):
        return predict(state, prev, which, nxt)
    mesh = state.mesh
    nodes, ends, t_n, t_tau = 0.0, 0.0, 0.0, 0.0
    for wi, st, fi in zip(w, chain, feats):
        to = PchipInterpolator(fn, fi)
        sig, sig_ends = to(mesh.nodes), to(mesh.breaks)
        e = st.mesh.interpolate(st.nodes, sig_ends)
        e[0], e[-1] = st.ends[0], st.ends[-1]          # the poles' collocation values
        nodes = nodes + wi * st.mesh.interpolate(st.nodes, sig)
        ends = ends + wi * e
        t_n = t_n + wi * st.mesh.interpolate(st.t_n[..., None], sig)[..., 0]
        t_tau = t_tau + wi * st.mesh.interpolate(st.t_tau[..., None], sig)[..., 0]
    params = sum(wi * st.params for wi, st in zip(w, chain))
    lay = state.layout
    guess = replace(state, X=lay.join(ends, nodes, params), t_n=t_n, t_tau=t_tau,
                    info=dict(anchor=state, extrapolated=True))
    if not admissible(lay, guess.X):
        return predict(state, prev, which, nxt)
    return guess


class BranchJump(ConvergenceError):
    """A continuation step converged to a state off the followed branch."""


def check_same_branch(state, prev, guess, new, which, nxt):
    """Reject a step whose velocity leaves the predicted path of the branch.

    Along a branch U(Bo) is smooth: with a secant predictor (previous state known) the
    new U must agree with the prediction to 1 %, with the seed alone (U roughly
    proportional to Bo) to 3 %, and from Bo = 0 with the sphere's -(2/9) Bo to 6 %.  Big
    steps otherwise converge, now and then, to another family (a vesicle at Delta = 0.8 that
    jumped from the prolate branch to one with an invaginated rear at Bo = 62.5 settled
    7 % slower than predicted).
    """
    U = new.velocity
    # the predictors say whether they extrapolated; for any other guess, whether it is not
    # the state itself
    extrapolated = getattr(guess, "info", {}).get("extrapolated", guess is not state)
    if which == "bond":
        if prev is not None and extrapolated:
            ref, tol = guess.velocity, 0.01
        elif state.bond > 0:
            ref, tol = state.velocity * nxt / state.bond, 0.03
        else:
            ref, tol = -2.0 / 9.0 * nxt, 0.06
    else:
        ref = guess.velocity if (prev is not None and extrapolated) else state.velocity
        tol = 0.01 if extrapolated else 0.03
    if abs(ref) > 0 and abs(U - ref) > tol * abs(ref):
        raise BranchJump(
            f"step to {which}={nxt:g} left the branch: U = {U:.6g} against the predicted "
            f"{ref:.6g} ({abs(U / ref - 1):.1%} > {tol:.0%})")


def walk(state, target, which, settings, step, min_step, max_step, progress, path,
          prev=None, predictor="secant", easy_outer=14, hard_outer=None,
          max_fraction=None):
    """Continue ``state`` in one parameter ('bond' or 'delta') up or down to ``target``.

    Uses a secant predictor from ``prev`` (the state before ``state`` on the path, same
    other parameter) when available: pointwise (``predictor`` 'secant') or with the
    feature points aligned ('aligned', :func:`aligned_predict`, quadratic from the third
    step on).  The step grows by 1.5 after a step of at most ``easy_outer`` outer
    iterations and, if ``hard_outer`` is given, shrinks by 0.7 after one of more than
    ``hard_outer``; with ``max_fraction`` no step is longer than that fraction of the
    parameter's value (on thin tethers the cost per unit Bo grows beyond ~5 %).  Returns
    (state, step, prev)."""
    guess_of = _predictor(predictor)
    prev2 = None
    current = getattr(state, which)
    if prev is not None and _off_the_line(prev, state, which):
        prev = None
    while abs(target - current) > 1e-12 * max(1.0, abs(target)):
        tried = _step_tried(step, current, min_step, max_fraction)
        nxt = current + np.sign(target - current) * min(tried, abs(target - current))
        delta = nxt if which == "delta" else state.delta
        bond = nxt if which == "bond" else state.bond
        guess = guess_of(state, prev, which, nxt) if predictor == "secant" else \
            aligned_predict(state, prev, which, nxt, prev2)
        try:
            new = solve_state(delta, bond, seed=guess, settings=settings)
            check_same_branch(state, prev, guess, new, which, nxt)
        except ConvergenceError as exc:
            # halved from what was tried, not from a longer step the bound cut short (a
            # ResolutionError propagates: a shorter step needs no fewer panels)
            step = 0.5 * tried
            if progress:
                progress(f"  step to {which}={nxt:g} failed ({exc}); halving to {step:g}")
            if step < min_step:
                raise _stalled(state, which, current, min_step) from exc
            continue
        path.append(_path_row(new))
        if progress:
            progress(_step_line(new))
        prev2, prev = prev, state
        state, current = new, nxt
        step = _next_step(step, new.info["outer_iterations"], easy_outer, hard_outer,
                          min_step, max_step)
    return state, step, prev


def _off_the_line(prev, state, which):
    """Whether the other parameter than ``which`` differs between ``prev`` and ``state``:
    a secant through both is then no prediction along the walk."""
    other = "delta" if which == "bond" else "bond"
    return abs(getattr(prev, other) - getattr(state, other)) > 1e-12


def _step_tried(step, current, min_step, max_fraction):
    """The step tried from ``current``: at most ``max_fraction`` of the parameter's value
    (not below ``min_step``)."""
    if max_fraction is not None and current != 0:
        return min(step, max(max_fraction * abs(current), min_step))
    return step


def _next_step(step, outer_iterations, easy_outer, hard_outer, min_step, max_step):
    """The step after a successful one that took ``outer_iterations``."""
    if outer_iterations <= easy_outer:
        return min(step * 1.5, max_step)
    if hard_outer is not None and outer_iterations > hard_outer:
        return max(0.7 * step, min_step)       # a hard step: the next one shorter
    return step


def _stalled(state, which, current, min_step):
    """The ContinuationError of a walk whose step fell below ``min_step``."""
    return ContinuationError(
        f"continuation in {which} stalled at {which}={current:g} (Delta="
        f"{state.delta:g}, Bo={state.bond:g}): no convergence with steps down to "
        f"{min_step:g}. Either the family ends here (a fold: no stationary state "
        "beyond) or the solver fails; the last converged state is kept.",
        last_state=state)


def _path_row(state):
    """The row of the continuation path (``path`` of :func:`continuation`) for ``state``."""
    info = state.info
    return dict(delta=state.delta, bo=state.bond, seconds=info["wall_seconds"],
                outer_iterations=info["outer_iterations"], panels=state.mesh.n_panels,
                velocity=state.velocity)


def _step_line(new):
    """The progress line of a converged continuation step."""
    info = new.info
    return (f"Delta {new.delta:.6g} Bo {new.bond:.6g}: U = {new.velocity:.10g}, "
            f"{info['outer_iterations']} outer iterations, {new.mesh.n_panels} "
            f"panels, residual {info['residual']:.1e}, {info['wall_seconds']:.2f} s")


def _predictor(name):
    if name not in PREDICTORS:
        raise ValueError(f"predictor must be one of {PREDICTORS}, got {name!r}")
    return predict if name == "secant" else aligned_predict


def continuation(delta, bond, seed=None, settings=None, bond_step=20.0, delta_step=0.05,
                 min_bond_step=0.5, max_bond_step=40.0, progress=None, predictor="secant",
                 final_settings=None, easy_outer=14, hard_outer=None, max_fraction=None,
                 residual_target=None):
    """The stationary state at (delta, bond) reached by continuation.

    From ``seed`` (a SteadyState) if given: first in Delta at the seed's Bo, then in Bo.
    Without a seed: the Bo = 0 (Helfrich) state at ``delta`` from a spheroid guess, then
    steps in Bo.  Steps are halved on failure and grow by 1.5 after easy successes.
    With ``final_settings`` the state reached is solved again with them
    (:func:`_final_solve`).  Returns (state, path) with path a list of dicts (delta, bo,
    seconds, ...: :func:`_path_row`).
    """
    settings = settings or SteadySettings()
    scene.check_case(delta, bond)
    path = []
    prev = None
    if seed is None:
        state = solve_state(delta, 0.0, settings=settings)
        path.append(_path_row(state))
        if progress:
            progress(f"Delta {delta:g} Bo 0: Helfrich state, {state.mesh.n_panels} panels, "
                     f"{state.info['wall_seconds']:.2f} s")
    else:
        state = seed
        prev = seed.info.get("previous")
        if abs(seed.delta - delta) > 1e-12:
            state, _, prev = walk(state, delta, "delta", settings, delta_step,
                                   delta_step / 64, 4 * delta_step, progress, path, prev,
                                   predictor, easy_outer, hard_outer)
    if abs(state.bond - bond) > 1e-12 * max(1.0, bond):
        state, _, prev = walk(state, bond, "bond", settings, bond_step, min_bond_step,
                               max_bond_step, progress, path, prev, predictor,
                               easy_outer, hard_outer, max_fraction)
    elif not path:
        # same parameters as the seed: re-solve with these settings (fresh checks)
        state = solve_state(delta, bond, seed=state, settings=settings)
        path.append(_path_row(state))
    if final_settings is not None:
        state = _final_solve(state, delta, bond, final_settings, residual_target, progress)
        path.append(_path_row(state))
    if prev is not None and abs(prev.delta - state.delta) < 1e-12 and prev.bond != state.bond:
        # kept for the secant predictor of whoever continues from this state
        state.info["previous"] = remesh_state(prev, state.breaks)
    return state, path


def _final_solve(coarse, delta, bond, final_settings, residual_target, progress):
    """The state at (delta, bond) solved again with ``final_settings`` from ``coarse``, the
    state the path reached there (to rounding); with ``residual_target`` the mesh
    tolerance is divided by 3 (at most four times) until the independent residual is at
    most that.  The result's info records the path's state (``path_state``) and the final
    mesh tolerance (``final_mesh_tol``)."""
    state = solve_state(delta, bond, seed=coarse, settings=final_settings)
    fine = final_settings
    for _ in range(4 if residual_target is not None else 0):
        if state.info["residual"] <= residual_target:
            break
        fine = replace(fine, mesh_tol=fine.mesh_tol / 3.0)
        if progress:
            progress(f"Delta {delta:g} Bo {bond:g}: residual {state.info['residual']:.1e}"
                     f" above {residual_target:g}; mesh_tol {fine.mesh_tol:.2g}")
        state = solve_state(delta, bond, seed=state, settings=fine)
    state.info["final_mesh_tol"] = fine.mesh_tol
    state.info["path_state"] = coarse
    if progress:
        progress(f"Delta {delta:g} Bo {bond:g} on the final mesh: U = "
                 f"{state.velocity:.10g} ({coarse.velocity:.10g} on the path's "
                 f"{coarse.mesh.n_panels} panels), {state.mesh.n_panels} panels, "
                 f"residual {state.info['residual']:.1e}")
    return state
