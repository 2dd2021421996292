"""Work-precision of the time stepper (`tether evolve`): error at a fixed time against cost.

Case: the Fig. 1 vesicle (Delta = 0.97, Bo = 490) released from the prolate spheroid, up
to T = 0.05 (the pear stage, before the tether: a window every tolerance can afford).
Three sweeps, each on one core:

* tolerance: the local error tolerance ``tol`` (normal displacement per step, R0) from
  1e-4 to 3e-7 with the default adaptive grid and the default scheme ROS2; reference: the
  run at ``tol`` = 1e-8;
* tolerance, ros34pw2: the same tolerances with the third-order scheme ROS34PW2, against
  the same reference;
* resolution: a fixed Fourier grid N (no grid adaptation) at ``tol`` = 1e-6; reference:
  N = 256 at the same tolerance.

Errors at T: the settling velocity U (relative), the centroid position (absolute, R0),
the shape (max distance between the two meridians sampled at equal fractions of their
arclength, after both are centred on their centroids; R0), and the conservation errors
of the run itself (area and volume drift, relative).  Columns: sweep, scheme, tol, N,
steps, rejected, seconds, and the errors.  Usage:

    python benchmarks/evolve_work_precision.py --out data/full/benchmarks/evolve_work_precision.csv
"""
import argparse
import platform
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from tether import code_version, threads
from tether.analysis.tables import write_csv
from tether.evolve.profiles import SpectralProfile
from tether.evolve.run import evolve
from tether.evolve.settings import EvolveSettings
from tether.evolve.spectral import basis

DELTA, BOND, T_END = 0.97, 490.0, 0.05
TOLS = (1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7)
TOL_REFERENCE = 1e-8
GRIDS = (48, 64, 96, 128, 192)
GRID_REFERENCE = 256
GRID_TOL = 1e-6
SAMPLES = 2001


def final_shape(rec, ev):
    """(r, z) at SAMPLES equal arclength fractions, z relative to the centroid."""
    st = ev.state
    B = basis(len(st.r), rec.settings.q, rec.settings.n)
    prof = SpectralProfile(B, st.r, st.z, np.zeros(len(st.r)))
    s = np.linspace(0.0, prof.length, SAMPLES)
    t = prof.theta_of_s(s)
    return prof.r_theta(t), prof.z_theta(t)


def one_run(settings):
    t0 = time.perf_counter()
    rec, ev = evolve(DELTA, BOND, "prolate", T_END, settings=settings, snapshot_times=[])
    seconds = time.perf_counter() - t0
    d = ev.last_diag
    r, z = final_shape(rec, ev)
    return dict(seconds=seconds, steps=rec.state.steps, rejected=rec.state.rejected,
                N=rec.state.N, velocity=d["velocity"], centroid=rec.state.z_offset + d["zc"],
                area_drift=rec.area_drift, volume_drift=rec.volume_drift,
                max_divergence=rec.max_div), (r, z)


def errors(q, shape, q_ref, shape_ref):
    dist = np.max(np.hypot(shape[0] - shape_ref[0], shape[1] - shape_ref[1]))
    return dict(velocity_error=abs(q["velocity"] / q_ref["velocity"] - 1.0),
                centroid_error=abs(q["centroid"] - q_ref["centroid"]),
                shape_error=float(dist))


def sweep(name, settings_list, reference_settings, log, reference=None):
    """Rows of one sweep; ``reference``: (quantities, shape) of a reference already run
    (then no reference row is written)."""
    rows = []
    if reference is None:
        log(f"{name}: reference run")
        q_ref, shape_ref = one_run(reference_settings)
        log(f"  reference: {q_ref['steps']} steps, N = {q_ref['N']}, "
            f"{q_ref['seconds']:.1f} s")
        rows.append(dict(sweep=name, scheme=reference_settings.scheme,
                         tol=reference_settings.tol, N_setting=reference_settings.N,
                         reference=True, **q_ref, velocity_error=0.0, centroid_error=0.0,
                         shape_error=0.0))
    else:
        q_ref, shape_ref = reference
    for st in settings_list:
        q, shape = one_run(st)
        e = errors(q, shape, q_ref, shape_ref)
        rows.append(dict(sweep=name, scheme=st.scheme, tol=st.tol, N_setting=st.N,
                         reference=False, **q, **e))
        log(f"  {st.scheme} tol {st.tol:.0e} N {st.N}: {q['steps']} steps, "
            f"{q['seconds']:.1f} s, U error {e['velocity_error']:.2e}, shape error "
            f"{e['shape_error']:.2e}")
    return rows, (q_ref, shape_ref)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--quick", action="store_true",
                    help="two tolerances and two grids only (smoke test)")
    args = ap.parse_args(argv)
    threads.limit(1)

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    base = EvolveSettings()
    tols = TOLS[:2] if args.quick else TOLS
    grids = GRIDS[:2] if args.quick else GRIDS
    rows, reference = sweep("tolerance", [replace(base, tol=t) for t in tols],
                            replace(base, tol=TOL_REFERENCE if not args.quick else 1e-6), log)
    rows += sweep("tolerance", [replace(base, tol=t, scheme="ros34pw2") for t in tols], None,
                  log, reference=reference)[0]
    fixed = replace(base, adapt_N=False, tol=GRID_TOL if not args.quick else 1e-5)
    rows += sweep("resolution", [replace(fixed, N=n) for n in grids],
                  replace(fixed, N=GRID_REFERENCE if not args.quick else 96), log)[0]
    df = pd.DataFrame(rows)
    df["delta"], df["bo"], df["t_end"] = DELTA, BOND, T_END
    df["code_version"] = code_version()
    df["machine"] = platform.processor() or platform.machine()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    write_csv(df, args.out)
    log(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
