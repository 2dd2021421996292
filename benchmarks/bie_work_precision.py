"""Work-precision of the boundary-integral core: drag error against wall time.

For rigid prolate spheroids of aspect ratio 1, 10, 100 and 200 translating along their
axis, solve the resistance problem on increasingly fine panels and record the relative
drag error (exact: Oberbeck), the max relative traction error (exact: t ~ x.n), the
number of unknowns and the median wall time of assembly + solve on ONE core (numba and
BLAS threads set to 1, tether.threads).  Variants compared in the same run:
graded panels with 16 or 8 nodes, and 16-node panels without pole grading.

Usage: python benchmarks/bie_work_precision.py --out data/full/benchmarks/bie_work_precision.csv
"""
import argparse
import platform
import sys
import time

import numpy as np
import pandas as pd

from tether import code_version, threads
from tether.atomic import atomic_output
from tether.bie.exact import ellipsoid_traction, spheroid_drag
from tether.bie.rigid import rigid_traction
from tether.surface.shapes import sphere, spheroid
from tether.bie.single_layer import single_layer_matrix

VARIANTS = {
    "graded n=16": dict(n=16, grade=True, panels=(2, 3, 4, 6, 8, 12, 16, 24, 32)),
    "graded n=8": dict(n=8, grade=True, panels=(2, 3, 4, 6, 8, 12, 16, 24, 32, 48)),
    "uniform n=16": dict(n=16, grade=False, panels=(4, 8, 16, 32, 64, 96)),
}
ASPECT_RATIOS = (1.0, 10.0, 100.0, 200.0)


def timed(fun, repeats):
    times = []
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fun()
        times.append(time.perf_counter() - t0)
    return out, float(np.median(times))


def run(repeats, quick=False):
    rigid_traction(sphere(1.0, 2, n=8))  # compile or load the kernels first
    rigid_traction(sphere(1.0, 2, n=16))
    rows = []
    for ar in ASPECT_RATIOS:
        exact = spheroid_drag(1.0, 1.0 / ar)
        for name, v in VARIANTS.items():
            panels = v["panels"][:4] if quick else v["panels"]
            for k in panels:
                mer = spheroid(1.0, 1.0 / ar, n_uniform=k, n=v["n"], grade=v["grade"])
                if 2 * mer.n_nodes > 6000:
                    continue
                res, seconds = timed(lambda: rigid_traction(mer), repeats)
                _, assembly = timed(lambda: single_layer_matrix(mer), repeats)
                _, tz = ellipsoid_traction(mer, exact)
                terr = float(np.max(np.abs(np.hypot(res.traction_r, res.traction_z - tz))
                                    / np.abs(tz)))
                rows.append(dict(aspect_ratio=ar, variant=name, order=v["n"], base_panels=k,
                                 panels=mer.n_panels, unknowns=res.n_unknowns,
                                 drag=res.drag, exact=exact,
                                 drag_rel_error=max(abs(res.drag - exact) / exact, 1e-17),
                                 traction_rel_error=terr, seconds=seconds,
                                 assembly_seconds=assembly, repeats=repeats))
                print(f"AR {ar:5g} {name:13s} panels {mer.n_panels:3d} unknowns "
                      f"{res.n_unknowns:5d} drag err {rows[-1]['drag_rel_error']:.1e} "
                      f"traction err {terr:.1e} {seconds:.3f} s", file=sys.stderr, flush=True)
    return pd.DataFrame(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="CSV file to write")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="first 4 resolutions only")
    args = ap.parse_args(argv)
    threads.limit(1)
    df = run(args.repeats, args.quick)
    with atomic_output(args.out) as tmp, open(tmp, "w") as fh:
        fh.write(f"# tether {code_version()} on {platform.processor() or platform.machine()}, "
                 f"python {platform.python_version()}, one thread, median of "
                 f"{args.repeats}\n")
        df.to_csv(fh, index=False)


if __name__ == "__main__":
    main()
