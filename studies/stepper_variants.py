"""ROS34PW2 with the four treatments of the frozen-kernel W's positive modes, side by side.

Usage: python studies/stepper_variants.py --evolve RUN.h5 --out OUT.json
           [--windows 0.4:0.55,0.7:0.85]

From the snapshots of a `tether evolve` run (the Fig. 1 run) each window [t0, t1] is run
again with the Fig. 1 settings (tol 5e-6, filter order 16, adaptive N up to 704, no step
cap) and scheme ROS34PW2, the positive real modes of W (eigenvalues above 10, recomputed
every 10 steps and at every change of N) treated as

* none: W as it is (deflate_every = 0);
* reflect: their eigenvalues lam -> -lam (the default);
* stable: lam -> -|w . J v|, the exact Jacobian's rate along the mode, made a decay;
* exact: W + (J - W) V Wl^T, W exact along the modes (its range no longer divergence-free);
* and "stable" again with tol = 1e-4 instead of 5e-6 (what then limits the step).

Recorded per window and variant: accepted and rejected steps, slow-growth caps, the time
reached (a variant that stops with an error records where and why), the largest N, U at
the end against the run's own U there, the area drift over the window, the step-to-step
jitter of U (the standard deviation of its second differences over the accepted steps,
relative to |U|; changes of the step size contribute to it too) and of the shape-change
rate (the same for its first differences, relative to its mean), wall seconds.

All in the centroid pressure gauge (``pressure_gauge = "none"``), whose W has the large
positive mode these treatments are about (docs/dynamics.md, "The pressure gauge").
"""
import argparse
import json
import sys
import time
from dataclasses import replace

import h5py
import numpy as np

from tether import code_version, threads
from tether.atomic import write_json_and_markdown
from tether.evolve.settings import EvolveError, EvolveSettings, EvolveState
from tether.evolve.stepper import Evolver

VARIANTS = {"none": dict(deflate_every=0), "reflect": dict(deflate="reflect"),
            "stable": dict(deflate="stable"), "exact": dict(deflate="exact"),
            # the default with a 20 times looser tolerance: is the step still set by it?
            "stable, tol 1e-4": dict(deflate="stable", tol=1e-4)}


def run_window(f, t0, t1, variant):
    a = f.attrs
    s = EvolveSettings(**json.loads(a["settings"]))
    s = replace(s, scheme="ros34pw2", N_max=704, deflate_every=10, pressure_gauge="none")
    s = replace(s, **VARIANTS[variant])
    snaps = {round(float(g.attrs["time"]), 12): g for _, g in f["snapshots"].items()}
    g = snaps[round(t0, 12)]
    state = EvolveState(r=g["grid_r"][()], z=g["grid_z"][()], t=t0, dt=1e-3)
    ev = Evolver(float(a["delta"]), float(a["bo"]), state, s)
    ev.frame()
    area0 = ev.history["area_rel_error"][-1]
    wall0 = time.perf_counter()
    error = ""
    try:
        while state.t < t1 * (1 - 1e-12):
            ev.step(t1)
    except EvolveError as exc:
        error = str(exc)
    U_steps = np.array(ev.history["velocity"])
    rate = np.array(ev.history["shape_rate"])
    jitter_U = float(np.std(np.diff(U_steps, 2)) / np.mean(np.abs(U_steps))) \
        if len(U_steps) > 3 else float("nan")
    jitter_rate = float(np.std(np.diff(rate)) / np.mean(rate)) if len(rate) > 2 \
        else float("nan")
    hist = f["history"]
    U_run = float(np.interp(state.t, hist["time"][()], hist["velocity"][()]))
    U = ev.last_diag["velocity"]
    return dict(variant=variant, t0=t0, t1=t1, t_reached=float(state.t), error=error,
                steps=int(state.steps), rejected=int(state.rejected),
                guard_rejections=int(ev.guard_rejections), trend_caps=int(ev.trend_caps),
                max_n_grid=int(max(ev.history["n_grid"])),
                velocity=float(U), velocity_of_the_run=U_run,
                velocity_difference=float(abs(U / U_run - 1.0)),
                area_drift=float(max(abs(x - area0) for x in ev.history["area_rel_error"])),
                velocity_jitter=jitter_U, shape_rate_jitter=jitter_rate,
                wall_seconds=time.perf_counter() - wall0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--evolve", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--windows", default="0.4:0.55,0.7:0.85")
    a = ap.parse_args(argv)
    threads.limit(1)
    windows = [tuple(float(x) for x in w.split(":")) for w in a.windows.split(",")]
    rows = []
    with h5py.File(a.evolve, "r") as f:
        for t0, t1 in windows:
            for variant in VARIANTS:
                row = run_window(f, t0, t1, variant)
                rows.append(row)
                print(f"[stepper_variants] [{t0:g}, {t1:g}] {variant}: t = "
                      f"{row['t_reached']:.4g}, {row['steps']} steps (+{row['rejected']}), "
                      f"N <= {row['max_n_grid']}, dU {row['velocity_difference']:.1e}, area "
                      f"{row['area_drift']:.1e}, jitter U {row['velocity_jitter']:.1e}, "
                      f"{row['wall_seconds']:.0f} s"
                      + (f"  stopped: {row['error'][:80]}" if row["error"] else ""),
                      file=sys.stderr, flush=True)
    res = dict(version=code_version(), source=str(a.evolve), windows=windows, runs=rows)
    write_json_and_markdown(res, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
