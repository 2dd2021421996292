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

The computations are tether.evolve.step_limits' (in the centroid pressure gauge, as
described there).

Every number goes to OUT.json; a line per item to stderr.  One core, ~3 minutes (item 4
adds ~1 minute at N = 352).
"""
import argparse
import sys
import time

import numpy as np

from tether import code_version, threads
from tether.atomic import write_json_and_markdown
from tether.evolve.files import read_record
from tether.evolve.frame import Frame
from tether.evolve.spectral import basis
from tether.evolve.step_limits import (PRESSURE, STEPS, loose_run, substep_errors,
                                       trial_error, with_kernel_derivative)


def log(msg):
    print(msg, file=sys.stderr, flush=True)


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
