"""Reach of the stationary family: continuation in Bo at fixed Delta until a target or a stall.

For one excess area, continues from the Bo = 0 Helfrich shape in steps of Bo (secant
predictor, step halving on failure, growth after easy steps) and records every converged
state (measurements, iterations, residuals, time) and every failed attempt, as CSV.  Used
to choose the sweep of the workflow (docs/sweep.md) and for the hard-case table.

Usage: python benchmarks/reach.py --delta 0.93 --bo-max 600 --out data/full/reach/d0.93.csv
"""
import argparse
import sys
import time

import pandas as pd

from tether import threads
from tether.analysis.measure import measure, profile_from_state
from tether.atomic import atomic_output
from tether.steady.continuation import predict
from tether.steady.solve import solve_state
from tether.steady.state import ConvergenceError, ResolutionError, SteadySettings

KEEP = ("has_tether", "tether_radius", "tether_length", "daughter_radius",
        "junction_tension", "daughter_tension", "mother_radius", "aspect_ratio",
        "shape_aspect_ratio", "daughter_radius_pole")


def run(delta, bo_max, step=20.0, min_step=0.25, max_step=40.0, settings=None,
        wall_limit=None):
    settings = settings or SteadySettings(max_panels=400)
    t_start = time.perf_counter()
    state = solve_state(delta, 0.0, settings=settings)
    prev = None
    rows = []
    bo = 0.0
    status = "reached"
    while bo < bo_max - 1e-9:
        if wall_limit and time.perf_counter() - t_start > wall_limit:
            status = "wall-time limit"
            break
        target = min(bo_max, bo + step)
        t0 = time.perf_counter()
        try:
            new = solve_state(delta, target, seed=predict(state, prev, "bond", target),
                              settings=settings)
        except (ConvergenceError, ResolutionError) as exc:
            rows.append(dict(delta=delta, bo=target, converged=False, reason=str(exc)[:200],
                             seconds=time.perf_counter() - t0, step=step))
            step *= 0.5
            if step < min_step or isinstance(exc, ResolutionError):
                status = f"stalled after Bo={bo:g}: {exc}"[:300]
                break
            continue
        m = measure(profile_from_state(new))
        info = new.info
        rows.append(dict(delta=delta, bo=target, converged=True, reason="",
                         seconds=time.perf_counter() - t0, step=step,
                         velocity=new.velocity, panels=new.mesh.n_panels,
                         n_nodes=info["n_nodes"], outer_iterations=info["outer_iterations"],
                         residual=info["residual"],
                         force_balance_error=info["force_balance_error"],
                         **{k: m[k] for k in KEEP}))
        print(f"Delta {delta:g} Bo {target:g}: r = {m['tether_radius']:.4g}, "
              f"{info['outer_iterations']} outer, {rows[-1]['seconds']:.1f} s",
              file=sys.stderr, flush=True)
        prev, state, bo = state, new, target
        if info["outer_iterations"] <= 14:
            step = min(1.5 * step, max_step)
    return pd.DataFrame(rows), status


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--delta", type=float, required=True)
    ap.add_argument("--bo-max", type=float, required=True)
    ap.add_argument("--wall-limit", type=float, default=None, help="seconds")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    threads.limit(1)
    df, status = run(args.delta, args.bo_max, wall_limit=args.wall_limit)
    with atomic_output(args.out) as tmp, open(tmp, "w") as fh:
        fh.write(f"# status: {status}\n")
        df.to_csv(fh, index=False)
    print(f"Delta {args.delta:g}: {status}", file=sys.stderr)


if __name__ == "__main__":
    main()
