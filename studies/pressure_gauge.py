"""The pressure gauges of the time stepper's frame side by side (docs/dynamics.md, "The
pressure gauge"; tether.evolve.frame.PRESSURE_GAUGES); the computations are
tether.evolve.gauge_comparison's.

Usage: python studies/pressure_gauge.py --evolve FIG1.h5 --states DIR --out OUT.json
           [--md OUT.md] [--parts DIR]

What is recorded per gauge (``trajectory`` along the Fig. 1 run, ``states``: the
stationary states of STATES and W_ONLY, ``pear``: the stepper from the displaced pear) and
why the gauges differ: the docstring of tether.evolve.gauge_comparison.

Each piece is written to --parts (default: OUT without .json + '_parts') when done, so an
interrupted run resumes.  One thread.
"""
import argparse
import json
import sys
from pathlib import Path

from tether import code_version, threads
from tether.analysis.measure import measure, profile_from_state
from tether.atomic import atomic_output, write_json_and_markdown
from tether.evolve.gauge_comparison import (GAUGES, PEAR, PEAR_FILTERS, PEAR_GAUGES, STATES,
                                            W_ONLY, format_eigenvalue, markdown,
                                            pear_relaxation, state_spectra, trajectory)
from tether.steady.files import write_state
from tether.steady.solve import solve_state
from tether.steady.state import SteadySettings


def log(msg):
    print(f"[pressure_gauge] {msg}", file=sys.stderr, flush=True)


def pear_state(parts):
    path = parts / "pear_d0.93_bo20.h5"
    if not path.exists():
        settings = SteadySettings()
        st = solve_state(PEAR[0], PEAR[1], settings=settings)
        write_state(path, st, measure(profile_from_state(st)), settings)
    return path


def _cached(path, compute):
    if path.exists():
        with open(path) as f:
            return json.load(f)
    res = compute()
    with atomic_output(path) as tmp, open(tmp, "w") as f:
        json.dump(res, f)
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--evolve", required=True)
    ap.add_argument("--states", required=True, help="directory with d<Delta>/bo<Bo>.h5")
    ap.add_argument("--out", required=True)
    ap.add_argument("--md", default=None)
    ap.add_argument("--parts", default=None)
    a = ap.parse_args(argv)
    threads.limit(1)
    out = Path(a.out)
    parts = Path(a.parts) if a.parts else out.with_name(out.stem + "_parts")
    parts.mkdir(parents=True, exist_ok=True)
    states = Path(a.states)
    traj = _cached(parts / "trajectory.json", lambda: trajectory(a.evolve, GAUGES, log))
    rows = []
    for delta, bo, N in STATES + W_ONLY:
        path = states / f"d{delta:g}" / f"bo{bo:g}.h5"
        for gauge in GAUGES:
            row = _cached(parts / f"state_d{delta:g}_bo{bo:g}_N{N}_{gauge}.json",
                          lambda: state_spectra(path, N, gauge,
                                                (delta, bo, N) not in W_ONLY))
            log(f"({delta:g}, {bo:g}) N = {N} {gauge}: "
                + ", ".join(format_eigenvalue(x) for x in row.get("eigenvalues", [])[:3])
                + "; W " + ", ".join(format_eigenvalue(x) for x in row["W"]["eigenvalues"]))
            rows.append(row)
    pear = pear_state(parts)
    for delta_, bo_, N in [PEAR]:
        for gauge in GAUGES:
            rows.append(_cached(parts / f"state_d{delta_:g}_bo{bo_:g}_N{N}_{gauge}.json",
                                lambda: state_spectra(pear, N, gauge)))
    relax = []
    for gauge in PEAR_GAUGES:
        for order in PEAR_FILTERS:
            relax.append(_cached(parts / f"pear_relaxation_{gauge}_filter{order}.json",
                                 lambda: pear_relaxation(pear, gauge, order)))
    res = dict(version=code_version(), gauges=list(GAUGES), trajectory=traj, states=rows,
               pear=relax)
    write_json_and_markdown(res, out, a.md, markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())
