"""What one time step costs, piece by piece, on a tethered shape of the Fig. 1 run.

Usage: python benchmarks/step_profile.py --evolve RUN.h5 --out OUT.json [--time 0.7]
           [--repeats 5]

On the grid shape of the snapshot nearest --time (one core, one BLAS thread) the pieces of
a step of tether.evolve.stepper are timed, each the median of --repeats calls: a frame
(single-layer assembly, its projection on the grid, the tension operators and solve), the
assembly alone, the projection alone, the W-method Jacobian, the stage factorisation, one
stage solve, the remeshing, W's positive modes (a dense eigendecomposition) and the exact
Jacobian along them.  Then whole steps of each scheme at a fixed step of 1e-3 (median
seconds per step over --repeats steps) and the count of each piece per step.
"""
import argparse
import json
import sys
import time
from dataclasses import replace

import h5py
import numpy as np

from tether import code_version, threads
from tether.atomic import atomic_output
from tether.bie.single_layer import single_layer_matrix
from tether.evolve import spectral
from tether.evolve.frame import Frame
from tether.evolve.mechanics import grid_single_layer, meridian
from tether.evolve.remesh import remesh
from tether.evolve.settings import EvolveSettings, EvolveState
from tether.evolve.stepper import Evolver


def median_seconds(f, repeats):
    f()                                   # compile / warm the caches
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--evolve", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--time", type=float, default=0.7)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args(argv)
    threads.limit(1)
    if a.repeats < 1:
        ap.error(f"--repeats must be at least 1, got {a.repeats}")
    with h5py.File(a.evolve, "r") as f:
        bond, delta = float(f.attrs["bo"]), float(f.attrs["delta"])
        settings = EvolveSettings(**json.loads(f.attrs["settings"]))
        snaps = sorted(f["snapshots"].values(), key=lambda g: abs(g.attrs["time"] - a.time))
        g = snaps[0]
        t, r, z = float(g.attrs["time"]), g["grid_r"][()], g["grid_z"][()]
    N = len(r)
    B = spectral.basis(N, settings.q, settings.n)
    fr = Frame(B, r, z, bond, 0.0)
    mer = meridian(B, r, z)
    S = single_layer_matrix(mer)
    c = 0.436 * 1e-3

    def lu():
        fr._lu = {}
        fr.stage_lu(c)

    def jac():
        for k in ("_J", "_Z", "_DZ"):
            fr.__dict__.pop(k, None)
        fr.jacobian()

    modes = fr.positive_modes()
    pieces = dict(
        frame=median_seconds(lambda: Frame(B, r, z, bond, 0.0), a.repeats),
        single_layer_assembly=median_seconds(lambda: single_layer_matrix(mer), a.repeats),
        grid_projection=median_seconds(lambda: grid_single_layer(B, S), a.repeats),
        jacobian=median_seconds(jac, a.repeats),
        stage_factorisation=median_seconds(lu, a.repeats),
        stage_solve=median_seconds(lambda: fr.stage_solve(c, fr.u), a.repeats),
        remesh=median_seconds(lambda: remesh(B, r, z, settings, 1e-9), a.repeats),
        positive_modes=median_seconds(fr.positive_modes, a.repeats),
        mode_correction=(median_seconds(lambda: fr.mode_correction(modes[1]), a.repeats)
                         if modes is not None else 0.0))
    steps = {}
    for scheme in ("ros2", "ros34pw2"):
        s = replace(settings, scheme=scheme, fixed_dt=1e-3)
        ev = Evolver(delta, bond, EvolveState(r=r.copy(), z=z.copy(), t=t, dt=1e-3), s)
        ev.step()
        ts = []
        for _ in range(max(a.repeats, 10)):
            t0 = time.perf_counter()
            ev.step()
            ts.append(time.perf_counter() - t0)
        steps[scheme] = dict(median_seconds_per_step=float(np.median(ts)),
                             mean_seconds_per_step=float(np.mean(ts)),
                             frames_per_step=ev.scheme.stages)
    res = dict(version=code_version(), source=a.evolve, time=t, N=N, q=settings.q,
               n=settings.n, repeats=a.repeats, pieces_seconds=pieces,
               modes=None if modes is None else [float(x) for x in modes[0]], steps=steps)
    with atomic_output(a.out) as tmp, open(tmp, "w") as f:
        json.dump(res, f, indent=1)
    print(json.dumps(res, indent=1), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
