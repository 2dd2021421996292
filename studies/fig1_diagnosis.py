"""Why the Fig. 1 run at t = 1 is not the stationary state: the numbers of docs/dynamics.md.

Usage: python studies/fig1_diagnosis.py --evolve data/full/evolve/fig1.h5
           --steady data/full/states/d0.97/bo490.h5 [--continued RUN.h5] --out OUT.json

1. Resolution of the dynamic state's velocity: its co-moving velocity max |u - U e_z| / |U|
   and relative shape-change rate max |sigma| kappa_max (tether.evolve.stepper) with the shape
   resampled (same Fourier series) on grids of N = 352-1024 nodes.
2. The stationary state as a fixed point of the time stepper's equations: the
   `tether steady` shape on evolve grids of N = 1024, 1408, 1760 (equidistributed), with
   the evolve's own tension solve: co-moving velocity, shape-change rate, U.
3. Exact transfer of the dynamic state onto a collocation mesh: its traction against the
   stationary form U t_rig + c n, component by component (the defects of the collocation
   equations), and the result of `tether steady` started from it.
4. With --continued (a run started from the final state of --evolve): the drift of U, L,
   R2 and r per unit time.

The computations are tether.dynamics.grid_diagnosis'.  All numbers go to OUT.json; a
one-line summary per item to stderr.  One core; ~5 minutes (item 2 at N = 1760 dominates).
"""
import argparse
import sys

from tether import code_version, threads
from tether.atomic import write_json_and_markdown
from tether.dynamics.grid_diagnosis import (drift, resampled_dynamic_state, state_numbers,
                                            steady_state_on_evolve_grids, transfer_numbers)
from tether.evolve.files import read_record
from tether.steady.files import read_attrs


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--evolve", required=True)
    ap.add_argument("--steady", required=True)
    ap.add_argument("--continued", default=None)
    ap.add_argument("--out", required=True)
    ap.add_argument("--dynamic-grids", default="352,512,704,1024")
    ap.add_argument("--steady-grids", default="1024,1408,1760")
    args = ap.parse_args(argv)
    threads.limit(1)
    rec = read_record(args.evolve)
    res = dict(code_version=code_version(), delta=rec.delta, bo=rec.bond,
               evolve=args.evolve, steady=args.steady)
    res["steady_attrs"] = {k: float(v) for k, v in read_attrs(args.steady).items()
                           if k in ("velocity", "tether_radius", "tether_length",
                                    "daughter_radius", "meridian_length")}
    log("1. the dynamic state on finer grids")
    res["dynamic_state"] = state_numbers(rec)
    res["dynamic_resampled"] = resampled_dynamic_state(
        rec, [int(v) for v in args.dynamic_grids.split(",")], log)
    log("2. the stationary state on evolve grids")
    res["steady_on_evolve_grid"] = steady_state_on_evolve_grids(
        args.steady, rec.delta, rec.bond, [int(v) for v in args.steady_grids.split(",")],
        log)
    log("3. exact transfer of the dynamic state onto a collocation mesh")
    res["transfer"] = transfer_numbers(rec, rec.delta, log)
    if args.continued:
        log("4. drift of the continued run")
        cont = read_record(args.continued)
        a, b = res["dynamic_state"], state_numbers(cont)
        dt = b["time"]
        res["continued"] = dict(duration=dt, end=b, rates=drift(a, b))
        log(f"  over {dt:.3g}: " + ", ".join(f"d{k}/dt = {v:+.3g}"
                                            for k, v in res["continued"]["rates"].items()))
    write_json_and_markdown(res, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
