"""Continuation of stationary states in Bo and Delta: secant predictor, step control,
and a guard against steps that converge to another branch."""
from dataclasses import replace

import numpy as np

from .. import scene
from .mesh import remesh_state
from .solve import solve_state
from .state import ConvergenceError, ResolutionError, SteadySettings, admissible


class ContinuationError(ConvergenceError):
    """Continuation stalled: the step fell below the minimum (a fold, or solver failure)."""

    def __init__(self, message, last_state=None):
        super().__init__(message)
        self.last_state = last_state


def predict(state, prev, which, nxt):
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
    if not admissible(lay, guess.X):
        return state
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


def walk(state, target, which, settings, step, min_step, max_step, progress, path,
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
        guess = predict(state, prev, which, nxt)
        try:
            new = solve_state(delta, bond, seed=guess, settings=settings)
            check_same_branch(state, prev, guess, new, which, nxt)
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
    scene.check_case(delta, bond)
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
            state, _, prev = walk(state, delta, "delta", settings, delta_step,
                                   delta_step / 64, 4 * delta_step, progress, path, prev)
    if abs(state.bond - bond) > 1e-12 * max(1.0, bond) or not path:
        if abs(state.bond - bond) <= 1e-12 * max(1.0, bond):
            # same parameters as the seed: re-solve with these settings (fresh checks)
            state = solve_state(delta, bond, seed=state, settings=settings)
            path.append(dict(delta=delta, bo=bond, seconds=state.info["wall_seconds"],
                             outer_iterations=state.info["outer_iterations"],
                             panels=state.mesh.n_panels, velocity=state.velocity))
        else:
            state, _, prev = walk(state, bond, "bond", settings, bond_step, min_bond_step,
                                   max_bond_step, progress, path, prev)
    if prev is not None and abs(prev.delta - state.delta) < 1e-12 and prev.bond != state.bond:
        # kept for the secant predictor of whoever continues from this state
        state.info["previous"] = remesh_state(prev, state.breaks)
    return state, path
