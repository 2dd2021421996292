"""Where the resumable run to rest of the Fig. 1 case stands, against `tether steady`.

Usage: python studies/fig1_rest_status.py --evolve REST.h5 --steady STATE.h5 --out OUT.json
       python studies/fig1_rest_status.py --budget REST.h5 SECONDS

Reads the run file of rule `evolve_fig1_rest` (complete or not) and the stationary state at
the same (Delta, Bo): time reached, whether both stationarity tests hold, the co-moving
velocity and shape-change rate, U, r, L and R2 with their relative differences to the
stationary state, steps, grid size and the run's accumulated wall time; and how fast the
run is closing in: the e-folding times of |U / U_steady - 1| and of the shape-change rate
from log-linear fits over the second half of the run's time, with the history sampled at
ten times (compare with -1/lambda of the slowest decaying mode of the linearised
evolution, docs/stability.md).

With --budget it prints the --max-wall that gives the run SECONDS more than it has had
(tether evolve's cap counts the wall time of all invocations of a resumed run): the
accumulated wall time of REST.h5.partial, else of REST.h5, else 0, plus SECONDS.
"""
import argparse
import json
import sys
from pathlib import Path

from tether import code_version
from tether.analysis.relaxation import approach_to_rest
from tether.atomic import atomic_output
from tether.evolve.files import read_record
from tether.steady.files import read_attrs

KEYS = ("velocity", "tether_radius", "tether_length", "daughter_radius")


def budget(run, seconds):
    """--max-wall for SECONDS more wall time than the run (or its checkpoint) has had."""
    run = Path(run)
    for path in (run.with_name(run.name + ".partial"), run):
        if path.exists():
            return float(read_attrs(path).get("wall_seconds", 0.0)) + seconds
    return seconds


def closing_in(evolve_path, steady_velocity, samples=10):
    """:func:`tether.analysis.relaxation.approach_to_rest` on the run's history."""
    h = read_record(evolve_path).history
    return approach_to_rest(h["time"], h["velocity"], h["shape_rate"], steady_velocity,
                            samples)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--budget":
        if len(argv) != 3:
            print("usage: fig1_rest_status.py --budget RUN.h5 SECONDS", file=sys.stderr)
            return 2
        print(f"{budget(argv[1], float(argv[2])):.0f}")
        return 0
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--evolve", required=True)
    ap.add_argument("--steady", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    ev, st = read_attrs(a.evolve), read_attrs(a.steady)
    res = dict(version=code_version(), source=a.evolve,
               final_time=float(ev["final_time"]), complete=bool(ev.get("complete", False)),
               stationary=bool(ev["stationary"]), steps=int(ev["steps"]),
               n_grid=int(ev["n_grid"]), wall_seconds=float(ev["wall_seconds"]),
               comoving_velocity=float(ev["residual"]), shape_rate=float(ev["shape_rate"]),
               area_drift=float(ev["area_drift"]), volume_drift=float(ev["volume_drift"]),
               run={k: float(ev[k]) for k in KEYS}, steady={k: float(st[k]) for k in KEYS},
               relative_difference={k: abs(float(ev[k]) / float(st[k]) - 1.0) for k in KEYS},
               closing_in=closing_in(a.evolve, float(st["velocity"])))
    with atomic_output(a.out) as tmp, open(tmp, "w") as f:
        json.dump(res, f, indent=1)
    print(f"[fig1_rest_status] t = {res['final_time']:.4g}, stationary {res['stationary']}, "
          f"U {res['run']['velocity']:.6g} (steady {res['steady']['velocity']:.6g}), "
          f"shape rate {res['shape_rate']:.2e}, N = {res['n_grid']}, e-folding of "
          f"|U / U_steady - 1| {res['closing_in']['velocity_gap_efold']:.3g}, "
          f"{res['wall_seconds']:.0f} s so far", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
