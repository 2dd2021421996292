"""What limits the time step on the slow manifold of the Fig. 1 run (docs/dynamics.md).

Usage: python studies/slow_manifold_step.py --evolve data/full/evolve/fig1_continued.h5
           --out data/full/benchmarks/slow_manifold_step.json [--kernel-derivative]

From the final state of --evolve (Delta = 0.97, Bo = 490, t = 2: the slow drift toward the
stationary state, where the run takes steps of ~1.5e-3 for 5 minutes per time unit):

1. The ROS2 error estimate max_j |e . n| of one trial step (tether.evolve.stepper) against the step
   size h, and the node where it peaks (r, z, the larger principal curvature there).
2. The true local error: one step of h against 2, 4 and 8 fixed substeps (no remeshing),
   max normal difference to the 8-substep result.  Its order in h says whether the
   estimate sees genuine dynamics (order 3) or a stiff mode (order 0).
3. A run with the tolerance loosened 1000-fold (5e-3): the step sizes it takes and the
   relative shape-change rate, which grows when the step leaves the scheme's stability
   region; the run's stop message if it stops (N_max = 704, at most 40 steps).
4. With --kernel-derivative: the same error estimates with the single layer's geometric
   derivative K = d(S_g Df)/d(r, z) at fixed Df (one-sided differences, 2N assemblies)
   added to the W-method's Jacobian, whose frozen-kernel approximation neglects it; a check
   of some of its columns (the rear pole, the junction) against central differences; and
   how many of 5 steps with it the spectral-tail guard rejects.

Everything is computed in the centroid pressure gauge (``pressure_gauge = "none"``: Df with
Bo z n, z from the centroid; tether.evolve.frame.PRESSURE_GAUGES), the frozen-kernel W this
study examines; docs/dynamics.md, "The pressure gauge", says what the other gauges change.

Every number goes to OUT.json; a line per item to stderr.  One core, ~3 minutes (item 4
adds ~1 minute at N = 352).
"""
import argparse
import copy
import dataclasses
import sys
import time

import numpy as np

from tether import code_version, threads
from tether.atomic import write_json_and_markdown
from tether.evolve.files import read_record
from tether.evolve.frame import Frame
from tether.evolve.mechanics import grid_velocity, kernel_derivative
from tether.evolve.scheme import ROS2
from tether.evolve.settings import EvolveError
from tether.evolve.spectral import basis
from tether.evolve.stepper import Evolver

PRESSURE = "none"

STEPS = (7.5e-4, 1.5e-3, 3e-3, 6e-3, 1e-2, 3e-2, 1e-1)


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def trial_error(fr, X0, h, bond):
    """Normal error estimate of one ROS2 trial step of size h from frame ``fr`` (its
    W-method Jacobian, with the frame's ``jacobian_correction`` if it has one)."""
    B = fr.B
    N = B.N
    c = ROS2.gamma * h
    _, e = ROS2.step(lambda v: fr.stage_solve(c, v),
                     lambda X: Frame(B, X[:N], X[N:], bond, 0.0, pressure=PRESSURE).u, X0, h,
                     fr.u)
    en = np.abs(e[:N] * fr.terms0["n_r"] + e[N:] * fr.terms0["n_z"])
    i = int(np.argmax(en))
    kappa = max(abs(fr.terms0["c_m"][i]), abs(fr.terms0["c_phi"][i]))
    return dict(h=h, max_normal_error=float(en[i]), node=i, r=float(fr.r[i]),
                z=float(fr.z[i]), kappa_max=float(kappa))


def substep_errors(rec, h, counts=(1, 2, 4, 8)):
    """One step of h against substeps (fixed steps, no remeshing): max normal difference."""
    st0 = rec.state
    B = basis(st0.N, rec.settings.q, rec.settings.n)
    fr = Frame(B, st0.r, st0.z, rec.bond, 0.0, pressure=PRESSURE)
    ends = []
    for m in counts:
        s = dataclasses.replace(rec.settings, fixed_dt=h / m, remesh=False, adapt_N=False,
                                pressure_gauge=PRESSURE)
        evo = Evolver(rec.delta, rec.bond, copy.deepcopy(st0), s)
        for _ in range(m):
            evo.step()
        ends.append((evo.state.r.copy(), evo.state.z + evo.state.z_offset))
    ref = ends[-1]
    out = []
    for m, (r, z) in zip(counts[:-1], ends[:-1]):
        dn = np.abs((r - ref[0]) * fr.terms0["n_r"] + (z - ref[1]) * fr.terms0["n_z"])
        out.append(dict(h=h, substeps=m, reference_substeps=counts[-1],
                        max_normal_difference=float(dn.max()), node=int(np.argmax(dn))))
    return out


def loose_run(rec, tol, steps=40, n_max=704):
    s = dataclasses.replace(rec.settings, tol=tol, N_max=n_max, pressure_gauge=PRESSURE)
    evo = Evolver(rec.delta, rec.bond, copy.deepcopy(rec.state), s)
    rows, message = [], None
    try:
        for _ in range(steps):
            h = evo.step()
            d = evo.last_diag
            rows.append(dict(h=h, shape_rate=d["shape_rate"], N=evo.state.N,
                             velocity=d["velocity"]))
    except EvolveError as exc:
        message = str(exc)
    return dict(tol=tol, steps=rows, stopped=message, guard_rejections=evo.guard_rejections)


def kernel_derivative_check(B, r, z, Df, columns, K):
    """Relative difference of K's columns (one-sided, eps 1e-7) to central differences
    with eps 1e-6: is the difference derivative accurate (smooth quadrature)?"""
    N = B.N
    X0 = np.concatenate([r, z])
    rows = []
    for j in columns:
        Xp, Xm = X0.copy(), X0.copy()
        Xp[j] += 1e-6
        Xm[j] -= 1e-6
        central = (grid_velocity(B, Xp[:N], Xp[N:], Df)
                   - grid_velocity(B, Xm[:N], Xm[N:], Df)) / 2e-6
        rows.append(dict(column=int(j), node=int(j % N), coordinate="r" if j < N else "z",
                         relative_difference=float(np.abs(K[:, j] - central).max()
                                                   / np.abs(central).max())))
    return rows


def with_kernel_derivative(rec, fr, X0):
    t0 = time.perf_counter()
    K = kernel_derivative(fr.B, fr.r, fr.z, fr.Df)
    seconds = time.perf_counter() - t0
    N = fr.B.N
    check = kernel_derivative_check(fr.B, fr.r, fr.z, fr.Df,
                                    (N - 1, N - 4, N - 37, 2 * N - 1, 2 * N - 37), K)
    Z, _ = fr.jacobian()
    fr_k = Frame(fr.B, fr.r, fr.z, fr.bond, 0.0, jacobian_correction=K, pressure=PRESSURE)
    errors = [trial_error(fr_k, X0, h, rec.bond) for h in STEPS]
    # five steps with K in the Jacobian (fixed N, so K stays conformable)
    s = dataclasses.replace(rec.settings, adapt_N=False, pressure_gauge=PRESSURE)
    evo = Evolver(rec.delta, rec.bond, copy.deepcopy(rec.state), s, jacobian_correction=K)
    hs = [evo.step() for _ in range(5)]
    return dict(seconds=seconds, difference_check=check, norm2_K=float(np.linalg.norm(K, 2)),
                norm2_frozen=float(np.linalg.norm(Z, 2)), errors=errors,
                five_steps=dict(h=hs, guard_rejections=evo.guard_rejections,
                                rejected=evo.state.rejected - rec.state.rejected))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--evolve", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--kernel-derivative", action="store_true")
    a = p.parse_args(argv)
    threads.limit(1)
    t_start = time.perf_counter()
    rec = read_record(a.evolve)
    st = rec.state
    B = basis(st.N, rec.settings.q, rec.settings.n)
    fr = Frame(B, st.r, st.z, rec.bond, 0.0, pressure=PRESSURE)
    X0 = np.concatenate([st.r, st.z])
    out = dict(source=a.evolve, time=st.t, N=st.N, step_in_run=st.dt,
               tol_in_run=rec.settings.tol, version=code_version())
    out["error_estimate"] = [trial_error(fr, X0, h, rec.bond) for h in STEPS]
    for row in out["error_estimate"]:
        log(f"[1] h {row['h']:.1e}: estimate {row['max_normal_error']:.2e} at node "
            f"{row['node']} (r {row['r']:.4f}, z {row['z']:.3f}, kappa {row['kappa_max']:.1f})")
    out["local_error"] = substep_errors(rec, 1.5e-3) + substep_errors(rec, 3e-3)
    for row in out["local_error"]:
        log(f"[2] h {row['h']:.1e}, {row['substeps']} substep(s): "
            f"{row['max_normal_difference']:.2e} from {row['reference_substeps']}")
    one = {row["h"]: row["max_normal_difference"] for row in out["local_error"]
           if row["substeps"] == 1}
    out["local_error_order"] = float(np.log2(one[3e-3] / one[1.5e-3]))
    log(f"[2] observed order of the one-step difference: {out['local_error_order']:.2f}")
    out["loose_tolerance"] = loose_run(rec, 1000.0 * rec.settings.tol)
    lt = out["loose_tolerance"]
    log(f"[3] tol {lt['tol']:g}: {len(lt['steps'])} steps, h max "
        f"{max([r['h'] for r in lt['steps']] or [0]):.2e}, shape rate max "
        f"{max([r['shape_rate'] for r in lt['steps']] or [0]):.2e}; stopped: {lt['stopped']}")
    if a.kernel_derivative:
        out["kernel_derivative"] = with_kernel_derivative(rec, fr, X0)
        kd = out["kernel_derivative"]
        for row in kd["errors"]:
            log(f"[4] h {row['h']:.1e}: estimate with K {row['max_normal_error']:.2e} at node "
                f"{row['node']}")
        log(f"[4] K against central differences: max relative difference "
            f"{max(r['relative_difference'] for r in kd['difference_check']):.1e}")
        log(f"[4] five steps with K: {kd['five_steps']['guard_rejections']} guard rejections")
    out["wall_seconds"] = time.perf_counter() - t_start
    write_json_and_markdown(out, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
