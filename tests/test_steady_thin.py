"""The stationary solver's thin-tether machinery: rounding-aware Newton, frozen-traction
homotopy, feature points and the aligned predictor, the thin-tether settings, the two-mesh
record of ``tether steady --path-mesh-tol``.

Fast tests use states at Bo <= 110 (no tether); the tethered ones (Delta = 0.93 up to
Bo = 400, ~1 min) are marked slow.
"""
import pickle
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from tether.bie.rigid import NEAR_NULL, rigid_traction
from tether.steady import continuation as cont
from tether.steady import files as io
from tether.steady import problem, solve, state
from tether.steady import shape_equation as se
from tether.steady.features import feature_points
from tether.steady.mesh import remesh_state

THIN = dict(uniform_pressure=True, reuse_factorisation=True, frozen_homotopy=True,
            rounding_floors=True, newton_krylov=False)


@pytest.fixture(scope="module")
def pear(pear_continuation):
    """(0.93, 100) and the state before it on the path (the suite's shared copy)."""
    st, _ = pickle.loads(pear_continuation)
    return st, st.info["previous"]


def test_newton_stops_at_its_rounding_floor(pear):
    st, _ = pear
    P = problem.ShapeProblem(st.mesh, st.delta, st.bond)
    # a step tolerance below the rounding noise of the steps cannot be met ...
    with pytest.raises(state.ConvergenceError, match="iterations"):
        P.newton(st.X, st.t_n, st.t_tau, tol=1e-18, max_iter=8)
    # ... unless the Newton may stop where full steps no longer reduce the residual
    X, its, res = P.newton(st.X, st.t_n, st.t_tau, tol=1e-18, max_iter=8, floor=1e-9)
    assert its < 8 and np.max(np.abs(X - st.X) / state.state_scale(P.layout, X)) < 1e-9
    assert res <= 10 * np.max(np.abs(P.residual(st.X, st.t_n, st.t_tau))) + 1e-12


def test_frozen_homotopy_reaches_the_frozen_solution(pear):
    st, _ = pear
    start = (st.delta, st.bond, st.X, st.t_n, st.t_tau)
    end = (st.delta, 110.0, st.t_n, st.t_tau)
    X = problem.frozen_homotopy(st.mesh, start, end)
    P = problem.ShapeProblem(st.mesh, st.delta, 110.0)
    direct, _, _ = P.newton(st.X, st.t_n, st.t_tau)
    assert np.max(np.abs(X - direct) / state.state_scale(P.layout, direct)) < 1e-9
    assert np.max(np.abs(P.residual(X, st.t_n, st.t_tau))) < 1e-8
    # a traction no shape can balance: the homotopy says so instead of returning
    with pytest.raises(state.ConvergenceError, match="homotopy"):
        problem.frozen_homotopy(st.mesh, start, (st.delta, 110.0, 1e4 * st.t_n, st.t_tau),
                                steps=2, min_fraction=0.25)


def test_feature_points_of_a_shape_without_a_neck():
    prev = solve.solve_state(0.93, 0.0)          # prolate: no neck at Bo = 0 and 20
    st = solve.solve_state(0.93, 20.0, seed=prev)
    pts = feature_points(st)
    assert len(pts) == 3 and pts[0] == 0.0 and pts[-1] == 1.0 and 0 < pts[1] < 1
    # the mother's equator: psi = pi / 2 there
    psi = st.mesh.interpolate(st.nodes[..., se.PSI], np.array([pts[1]]))
    assert abs(psi[0] - np.pi / 2) < 1e-10
    # without a neck the aligned predictor is the secant one
    a = cont.aligned_predict(st, prev, "bond", 40.0)
    b = cont.predict(st, prev, "bond", 40.0)
    assert np.array_equal(a.X, b.X) and a.info["anchor"] is st and a.info["extrapolated"]


def test_feature_points_of_a_pear(pear):
    # (0.93, 100) is a pear whose rear bulb is joined by a neck: all six points
    st, _ = pear
    pts = feature_points(st)
    assert len(pts) == 6 and np.all(np.diff(pts) > 0)
    r = st.mesh.interpolate(st.nodes[..., se.R], pts[1:-1])
    assert r[1] < r[0] and r[1] < r[3]              # the neck is narrower than both bulbs


def test_thin_tether_settings_give_the_same_state(pear):
    st, prev = pear
    guess = cont.predict(st, prev, "bond", 110.0)
    normal = solve.solve_state(0.93, 110.0, seed=guess)
    thin = solve.solve_state(0.93, 110.0, seed=guess,
                             settings=replace(state.SteadySettings(), **THIN))
    assert abs(thin.velocity / normal.velocity - 1) < 1e-10
    assert thin.info["compartments"] == 1 and thin.info["residual"] < 1e-7


def test_outer_iteration_accepts_in_the_tractions_noise_band(pear, monkeypatch):
    # the traction of every iterate carries a rounding error of 3e-7 of its maximum, of
    # alternating sign, along a mode that moves no shape (a uniform normal traction,
    # which the pressure absorbs; on the thinnest tethers, r ~ 0.001, the tube's
    # near-null modes keep the traction change at 1e-7 to 1e-6 so): the traction change
    # then never falls below 1e-7, and the outer iteration must still accept once U has
    # settled, with an exact inner solve, instead of spinning to max_outer
    st, prev = pear
    guess = cont.predict(st, prev, "bond", 110.0)
    settings = replace(state.SteadySettings(), **THIN, tol=1e-8)
    clean = solve.solve_state(0.93, 110.0, seed=guess, settings=settings)
    exact = solve.rigid_traction_at_nodes
    calls = [0]

    def noisy(mesh, X, *args, **kwargs):
        t_n, t_tau, *rest = exact(mesh, X, *args, **kwargs)
        calls[0] += 1
        scale = 3e-7 * max(np.max(np.abs(t_n)), np.max(np.abs(t_tau)))
        return (t_n + (-1) ** calls[0] * scale, t_tau, *rest)

    monkeypatch.setattr(solve, "rigid_traction_at_nodes", noisy)
    s = solve.solve_state(0.93, 110.0, seed=guess, settings=settings)
    changes = [h["traction_change"] for h in s.info["history"]]
    assert min(changes) > 1e-7          # the noise band the test is about
    assert s.info["outer_iterations"] < 20
    assert abs(s.velocity / clean.velocity - 1) < 1e-8


@pytest.fixture(scope="module")
def tethered():
    """(0.93, 380), (0.93, 400) with the thin-tether settings, and (0.93, 440) (~1 min)."""
    settings = replace(state.SteadySettings(), **THIN)
    before, _ = cont.continuation(0.93, 380.0, settings=settings, predictor="aligned")
    # one step 380 -> 400, so that the state before (0.93, 400) on its path is (0.93, 380)
    st, _ = cont.continuation(0.93, 400.0, seed=before, settings=settings, bond_step=20.0,
                              predictor="aligned")
    prev = remesh_state(st.info["previous"], st.breaks)
    assert prev.bond == 380.0
    far = solve.solve_state(0.93, 440.0, seed=cont.aligned_predict(st, prev, "bond", 440.0),
                            settings=settings)
    return st, prev, far, settings


@pytest.mark.slow
def test_aligned_predictor_moves_the_junctions(tethered):
    # the step 380, 400 -> 440: the aligned prediction is closer to the state at 440 in H
    # than the pointwise secant one, and its feature points closer than the state's own
    st, prev, far, _ = tethered
    fc, fp, ff = feature_points(st), feature_points(prev), feature_points(far)
    assert len(fc) == len(fp) == len(ff) == 6           # poles, equators, neck, flare
    guess = cont.aligned_predict(st, prev, "bond", far.bond)
    secant = cont.predict(st, prev, "bond", far.bond)
    true = remesh_state(far, st.breaks)
    lay = st.layout
    scale = state.state_scale(lay, true.X)

    def error(g):
        return lay.split(np.abs(g.X - true.X) / scale)[1][..., se.H].max()

    # measured: the pointwise extrapolation is not an admissible shape (the secant
    # predictor falls back to the state at 400, H off by 97 % of its scale); the aligned
    # one is, off by 62 %
    assert guess.info["extrapolated"]
    assert error(guess) < error(secant), (error(guess), error(secant))
    assert np.max(np.abs(feature_points(guess) - ff)) < np.max(np.abs(fc - ff))


@pytest.mark.slow
def test_thin_tether_state_is_resolved_and_pressure_corrected(tethered):
    # the compartment mode is fixed where it is near-null (its gain below NEAR_NULL: at
    # 440, r = 0.017, not yet at 400, r = 0.020), and the state is resolved either way
    st, _, far, _ = tethered
    for s in (st, far):
        gain = rigid_traction(state.state_meridian(s.mesh, s.X), uniform_pressure=True)
        assert (s.info["compartments"] == 2) == (gain.neck_gain < NEAR_NULL)
        assert (s.info["pressure_correction"] > 0) == (s.info["compartments"] == 2)
        assert s.info["force_balance_error"] < 1e-10 and s.info["residual"] < 1e-7
    assert far.info["compartments"] == 2


@pytest.mark.slow
def test_cli_path_mesh_records_both_meshes(tmp_path, tethered):
    st, _, _, settings = tethered
    seed = tmp_path / "seed.h5"
    from tether.analysis.measure import measure, profile_from_state
    io.write_state(seed, st, measure(profile_from_state(st)), settings)
    out = tmp_path / "s.h5"
    proc = subprocess.run(
        [sys.executable, "-m", "tether.cli", "steady", "--delta", "0.93", "--bo", "420",
         "--seed", str(seed), "--out", str(out), "--thin-tethers", "--predictor", "aligned",
         "--path-mesh-tol", "1e-10", "--mesh-tol", "1e-12", "--max-panels", "400",
         "--residual-target", "3e-10",
         "--threads", "1", "--quiet"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    a = io.read_attrs(out)
    assert a["mesh_check_mesh_tol"] == 1e-10 and a["n_panels"] > a["mesh_check_n_panels"]
    assert a["mesh_check_difference"] < 1e-8 and a["compartments"] == 2
    assert abs(a["mesh_check_velocity"] / a["velocity"] - 1) <= a["mesh_check_difference"]
    # the final mesh is refined until the residual meets its target (at most 4 times)
    assert a["final_mesh_tol"] <= 1e-12
    assert a["residual"] <= 3e-10 or a["final_mesh_tol"] < 1.3e-14


def test_a_failed_step_is_halved_from_the_step_tried(pear, monkeypatch):
    # with max_fraction the step tried is at most 4 % of Bo (4 at Bo = 100): a failure
    # halves that, not the longer step the bound cut short (which retried the same Bo)
    st, _ = pear
    tried = []

    def fail(delta, bond, seed=None, settings=None):
        tried.append(bond)
        raise state.ConvergenceError("no convergence")

    monkeypatch.setattr(cont, "solve_state", fail)
    with pytest.raises(cont.ContinuationError):
        cont.walk(st, 200.0, "bond", state.SteadySettings(), 100.0, 0.5, 250.0, None, [],
                  max_fraction=0.04)
    assert tried == [104.0, 102.0, 101.0, 100.5]
