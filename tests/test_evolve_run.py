"""Time-dependent runs: exact sphere, Bo = 0 relaxation, temporal order, conservation,
agreement with the stationary solver, command line (output, errors, resume)."""
import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

from tether.cli.main import main
from tether.evolve.frame import Frame
from tether.evolve.initial import initial_state, prolate_grid
from tether.evolve.run import evolve
from tether.evolve.settings import EvolveSettings
from tether.evolve.spectral import basis
from tether.evolve.stepper import Evolver
from tether.steady.files import read_attrs
from tether.surface.membrane import bending_energy
from tether.steady.solve import solve_state

from helpers import observed_order


# ---------------------------------------------------------------------------- exact checks
@pytest.mark.parametrize("scheme", ["ros2", "ros34pw2"])
def test_sphere_settles_like_a_rigid_sphere_without_deforming(scheme):
    bo = 10.0
    s = EvolveSettings(N=32, gauge="mean", remesh=False, adapt_N=False, dt0=1e-3, tol=1e-8,
                       scheme=scheme)
    rec, ev = evolve(0.0, bo, "sphere", t_end=0.05, settings=s, snapshot_times=[])
    U = np.array(rec.history["velocity"])
    assert np.max(np.abs(U / (-2.0 * bo / 9.0) - 1.0)) < 1e-10
    st = ev.state
    assert np.max(np.abs(np.hypot(st.r, st.z) - 1.0)) < 1e-11      # stays a unit sphere
    assert abs(rec.history["centroid"][-1] - (-2.0 * bo / 9.0) * 0.05) < 1e-10
    g = ev.frame().gamma
    assert np.max(np.abs(g - (-bo / 3.0) * st.z - np.mean(g + bo / 3.0 * st.z))) < 1e-9
    # a drop would give -(4/15) Bo: the inextensibility is what makes it -(2/9) Bo
    assert abs(U[-1] + 4.0 * bo / 15.0) > 0.1
    assert np.max(rec.history["shape_rate"]) < 1e-9          # no shape change at all


def test_stationarity_needs_both_a_rigid_velocity_and_a_slow_shape_change():
    s = EvolveSettings(N=32, stat_tol=1e-6, stat_rate=1e-3)
    ev = Evolver(0.93, 100.0, initial_state(0.93, "prolate", s), s)
    rigid = dict(velocity=-50.0, rigid_residual=1e-5, shape_rate=1e-4)
    ev.last_diag = rigid
    assert ev.stationary_now()
    # the Fig. 1 situation at t = 1: rigid to 2e-4 |U| overall, a small daughter deforming
    ev.last_diag = dict(rigid, shape_rate=0.15)
    assert not ev.stationary_now()
    ev.last_diag = dict(rigid, rigid_residual=1e-3)
    assert not ev.stationary_now()


def test_shape_rate_is_the_normal_velocity_times_the_larger_curvature():
    N = 64
    B = basis(N)
    r, z = prolate_grid(0.93, N)
    fr = Frame(B, r, z, 200.0, 0.0)
    d = fr.diagnostics()
    t = fr.terms0
    sigma = np.abs(fr.u[:N] * t["n_r"] + (fr.u[N:] - d["velocity"]) * t["n_z"])
    kappa = np.maximum(np.abs(t["c_m"]), np.abs(t["c_phi"]))
    assert d["shape_rate"] == pytest.approx(np.max(sigma * kappa), rel=1e-12)
    # a prolate spheroid at Bo = 200 is far from stationary: rate of order U kappa
    assert d["shape_rate"] > 1e-2 * abs(d["velocity"])


def test_bo0_energy_decreases_monotonically_at_fixed_area_and_volume():
    s = EvolveSettings(N=48, dt0=1e-4, tol=3e-6, adapt_N=False)
    rec, _ = evolve(0.93, 0.0, "prolate", t_end=0.15, settings=s, snapshot_times=[])
    h = rec.history
    E = np.array(h["bending_energy"])
    assert E[-1] < E[0] - 0.2                      # it relaxes (30.69 -> 30.1 here)
    assert np.all(np.diff(E) < 0)                  # strictly, at every step
    assert np.max(np.abs(h["area_rel_error"])) < 1e-7
    assert np.max(np.abs(h["volume_rel_error"])) < 1e-7
    assert np.max(h["max_divergence"]) < 1e-8
    assert np.max(np.abs(h["velocity"])) < 1e-8     # nothing settles at Bo = 0


def _fixed_step_errors(t_end, steps, reference_steps, **settings):
    """Max node-position differences at t_end between runs of ``steps`` fixed steps (no
    remeshing, fixed N: the nodes obey one ODE) and the run of ``reference_steps``."""
    finals = {}
    for m in tuple(steps) + (reference_steps,):
        s = EvolveSettings(N=48, fixed_dt=t_end / m, remesh=False, adapt_N=False, **settings)
        rec, ev = evolve(0.93, 50.0, "prolate", t_end=t_end, settings=s, snapshot_times=[])
        finals[m] = np.concatenate([ev.state.r, ev.state.z + ev.state.z_offset])
    hs = np.array([t_end / m for m in steps])
    err = np.array([np.max(np.abs(finals[m] - finals[reference_steps])) for m in steps])
    return hs, err


@pytest.mark.slow
def test_temporal_order_of_ros2_is_two():
    # larger steps, h >= t_end/8, show the order reduction of W-methods on stiff problems:
    # local orders 1.6-1.8; the asymptotic range starts near h = t_end/16
    hs, err = _fixed_step_errors(4e-3, (16, 32, 64), 256)
    p = observed_order(hs, err)
    assert 1.85 < p < 2.2, (p, err)
    assert err[-1] < 1e-6


@pytest.mark.slow
def test_temporal_order_of_ros34pw2_is_three():
    # the same problem (deflation off: with it W changes every deflate_every steps, which
    # keeps the order but makes the error constant depend on the step count)
    hs, err = _fixed_step_errors(4e-3, (8, 16, 32), 128, scheme="ros34pw2", deflate_every=0)
    p = observed_order(hs, err)
    assert 2.7 < p < 3.4, (p, err)
    assert err[-1] < 1e-7


# ---------------------------------------------------------------------------- long checks
@pytest.mark.slow
def test_filter_order_changes_no_physics_away_from_fig1():
    # the Fig. 1 rule uses the wider filter of order 16 (docs/dynamics.md); at another
    # (Delta, Bo) it must give the same dynamics as the default order 36, to the temporal
    # error of the tolerance
    runs = {}
    for order in (16, 36):
        s = EvolveSettings(N=96, tol=1e-6, filter_order=order)
        rec, ev = evolve(1.2, 200.0, "prolate", t_end=0.03, settings=s, snapshot_times=[])
        runs[order] = (rec, ev)
    U = {k: v[1].last_diag["velocity"] for k, v in runs.items()}
    L = {k: v[1].last_diag["length"] for k, v in runs.items()}
    assert abs(U[16] / U[36] - 1.0) < 1e-6, U
    assert abs(L[16] / L[36] - 1.0) < 1e-6, L
    for rec, _ in runs.values():
        assert rec.area_drift < 1e-6 and rec.volume_drift < 1e-6


@pytest.mark.slow
def test_bo0_relaxation_reaches_the_helfrich_state():
    st = solve_state(0.93, 0.0)
    s = EvolveSettings(N=48, dt0=1e-4, tol=3e-6, stat_tol=1e-5, adapt_N=False)
    rec, ev = evolve(0.93, 0.0, "prolate", settings=s, snapshot_times=[])
    assert rec.stationary
    E = np.array(rec.history["bending_energy"])
    # monotone down to the discrete energy's noise floor at stationarity (remeshing changes
    # its quadrature by ~1e-12 relative once the shape no longer moves)
    assert np.all(np.diff(E) < 1e-11 * E[0])
    assert E[-1] < E[0] - 0.7
    assert abs(E[-1] / bending_energy(st.meridian()) - 1.0) < 1e-6
    assert rec.area_drift < 1e-6 and rec.volume_drift < 1e-6


@pytest.mark.slow
def test_long_time_limit_matches_the_stationary_solver():
    bo = 50.0
    st = solve_state(0.93, bo)
    s = EvolveSettings(N=64, dt0=1e-5, tol=3e-6, stat_tol=1e-5)
    rec, ev = evolve(0.93, bo, "prolate", settings=s, snapshot_times=[])
    assert rec.stationary
    U = ev.last_diag["velocity"]
    assert abs(U / st.velocity - 1.0) < 1e-5          # target: 1e-4
    assert abs(ev.last_diag["length"] / st.length - 1.0) < 1e-4
    assert rec.area_drift < 1e-6 and rec.volume_drift < 1e-6 and rec.max_div < 1e-8


# ---------------------------------------------------------------------------- command line
def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "tether.cli", "evolve", *args],
                          capture_output=True, text=True, **kw)


def test_bad_input_names_the_parameter(tmp_path):
    out = tmp_path / "x.h5"
    for args, word in ((["--delta", "0", "--bo", "1"], "--delta"),
                       (["--delta", "-1", "--bo", "1"], "--delta"),
                       (["--delta", "nan", "--bo", "1"], "--delta"),
                       (["--delta", "0.9", "--bo", "-3"], "--bo"),
                       (["--delta", "0.9", "--bo", "nan"], "--bo"),
                       (["--delta", "0.9", "--bo", "1", "--t-end", "0"], "--t-end"),
                       (["--delta", "0.9", "--bo", "1", "--initial", "nope.h5"], "--initial"),
                       (["--delta", "0.9", "--bo", "1", "--filter-order", "-1"],
                        "--filter-order"),
                       (["--delta", "0.9", "--bo", "1", "--stat-rate", "0"], "--stat-rate")):
        proc = _cli(*args, "--out", str(out))
        assert proc.returncode == 2, proc.stderr
        assert word in proc.stderr and "Traceback" not in proc.stderr
        assert not out.exists()


def test_cli_output_and_resume(tmp_path):
    common = ["evolve", "--delta", "0.93", "--bo", "20", "--t-end", "0.004", "--grid", "48",
              "--quiet", "--snapshots", "0,0.002,0.004"]
    full = tmp_path / "full.h5"
    assert main(common + ["--out", str(full)]) == 0
    a = read_attrs(full)
    for k in ("delta", "bo", "velocity", "tether_radius", "tether_length", "mother_radius",
              "daughter_radius", "junction_tension", "daughter_tension", "aspect_ratio",
              "area_rel_error", "volume_rel_error", "residual", "n_nodes", "wall_seconds",
              "version", "stationary", "final_time", "area_drift", "volume_drift",
              "max_surface_divergence", "shape_rate"):
        assert k in a, k
    assert a["complete"] and abs(a["final_time"] - 0.004) < 1e-12
    assert json.loads(a["settings"])["filter_order"] == 36      # the documented default
    assert a["area_drift"] < 1e-7 and a["max_surface_divergence"] < 1e-8
    with h5py.File(full) as f:
        snaps = [f["snapshots"][k] for k in sorted(f["snapshots"])]
        assert [round(float(g.attrs["time"]), 12) for g in snaps][:3] == [0.0, 0.002, 0.004]
        for g in snaps:
            assert {"s", "r", "z", "tension"} <= set(g)
        for k in ("time", "velocity", "centroid", "length", "min_radius", "bending_energy",
                  "area_rel_error", "volume_rel_error", "max_divergence", "dt", "shape_rate"):
            assert len(f["history"][k]) == len(f["history"]["time"]) > 3
    # interrupted after 3 steps (exit 4, file marked incomplete), then resumed
    part = tmp_path / "part.h5"
    assert main(common + ["--out", str(part), "--max-steps", "3"]) == 4
    assert not read_attrs(part)["complete"]
    assert main(common + ["--out", str(part), "--resume"]) == 0
    b = read_attrs(part)
    assert b["complete"]
    assert abs(b["velocity"] - a["velocity"]) < 1e-9 * abs(a["velocity"])
    assert abs(b["final_time"] - a["final_time"]) < 1e-12


def test_cli_ros34pw2_resume(tmp_path, capsys):
    # ros34pw2 is chosen on the command line and kept by --resume; the positive modes of
    # W are recomputed after a resume (they are not checkpointed), so the resumed run agrees
    # with the uninterrupted one to the step tolerance, not bit for bit
    common = ["evolve", "--delta", "0.93", "--bo", "100", "--t-end", "0.01", "--grid", "48",
              "--quiet", "--snapshots", "0,0.01", "--scheme", "ros34pw2"]
    full = tmp_path / "full.h5"
    assert main(common + ["--out", str(full)]) == 0
    a = read_attrs(full)
    settings = json.loads(a["settings"])
    assert settings["scheme"] == "ros34pw2" and settings["deflate_every"] == -1
    part = tmp_path / "part.h5"
    assert main(common + ["--out", str(part), "--max-steps", "3"]) == 4
    other = ["--scheme" if x == "--scheme" else ("ros2" if x == "ros34pw2" else x)
             for x in common]
    capsys.readouterr()
    assert main(other + ["--out", str(part), "--resume"]) == 2
    assert "--scheme" in capsys.readouterr().err
    assert main(common + ["--out", str(part), "--resume"]) == 0
    b = read_attrs(part)
    assert b["complete"] and b["steps"] == a["steps"]
    assert abs(b["velocity"] / a["velocity"] - 1.0) < 1e-7


def test_the_guard_remeshes_the_start_on_the_trials_grid():
    # at (1.5, 490) from the prolate shape, with the hard-case settings, the third trial's
    # remeshed grid fires the tail guard while the start's own tail would coarsen it from
    # N = 96 to 72: the start is remeshed on the trial's N to compare like with like
    s = EvolveSettings(tol=5e-6, filter_order=16, N_max=704)
    rec, ev = evolve(1.5, 490.0, "prolate", t_end=2e-4, settings=s, snapshot_times=[])
    assert rec.complete and ev.state.t == pytest.approx(2e-4, rel=1e-12)
    assert rec.area_drift < 1e-8 and rec.volume_drift < 1e-8
