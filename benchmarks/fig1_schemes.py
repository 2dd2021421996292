"""The Fig. 1 run to t = 1 with the two time integrators, side by side on one machine.

Usage: python benchmarks/fig1_schemes.py --out data/full/benchmarks/fig1_schemes.json
           [--md OUT.md] [--pairs 1] [--workdir DIR] [--busy]

The command of rule `evolve_fig1` (Delta = 0.97, Bo = 490 from the prolate spheroid,
--tol 5e-6 --filter-order 16 --t-end 1, one BLAS thread) is run with --scheme ros2 and
--scheme ros34pw2, in turn (A B A B ...: a drift of the machine's speed falls on both),
each as a fresh process; wall and CPU seconds are the operating system's accounting of
the finished child.  With --busy a process doing matrix products (one BLAS thread) runs
beside them on the other core, the condition under which the workflow's own jobs run.

Recorded per run: wall and CPU seconds, accepted and rejected steps, final N, U(1), the
area and volume drifts, and the run's max div_s u; the summary gives the ratio of the
medians and the differences of U(1) between the schemes.
"""
import argparse
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np

from tether import code_version
from tether.analysis.markdown import markdown_table
from tether.atomic import write_json_and_markdown
from tether.threads import environment

CASE = ["--delta", "0.97", "--bo", "490", "--initial", "prolate", "--t-end", "1",
        "--tol", "5e-6", "--filter-order", "16", "--threads", "1", "--quiet",
        "--snapshots", "0,1"]
SCHEMES = ("ros2", "ros34pw2")

BUSY = r"""
import numpy as np
A = np.random.default_rng(1).random((600, 600))
while True:
    A = A @ A; A /= np.abs(A).max()
"""


def one_run(scheme, out):
    env = environment(1)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(["tether", "evolve", *CASE, "--scheme", scheme, "--out", str(out)],
                   env=env, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    with h5py.File(out, "r") as f:
        a = f.attrs
        h = f["history"]
        row = dict(scheme=scheme, wall_seconds=wall, cpu_seconds=cpu,
                   steps=int(a["steps"]), rejected=int(a["rejected_steps"]),
                   n_grid=int(a["n_grid"]), velocity=float(a["velocity"]),
                   area_drift=float(a["area_drift"]), volume_drift=float(a["volume_drift"]),
                   max_divergence=float(a["max_surface_divergence"]),
                   tether_radius=float(a["tether_radius"]),
                   tether_length=float(a["tether_length"]),
                   daughter_radius=float(a["daughter_radius"]),
                   max_n_grid=int(np.max(h["n_grid"][()])))
    return row


def summary(rows):
    med = {s: float(np.median([r["wall_seconds"] for r in rows if r["scheme"] == s]))
           for s in SCHEMES}
    cpu = {s: float(np.median([r["cpu_seconds"] for r in rows if r["scheme"] == s]))
           for s in SCHEMES}
    last = {r["scheme"]: r for r in rows}
    ref, new = last["ros2"], last["ros34pw2"]
    return dict(median_wall_seconds=med, median_cpu_seconds=cpu,
                wall_ratio_ros2_over_ros34pw2=med["ros2"] / med["ros34pw2"],
                velocity_relative_difference=abs(new["velocity"] / ref["velocity"] - 1.0),
                tether_radius_relative_difference=abs(new["tether_radius"]
                                                      / ref["tether_radius"] - 1.0),
                tether_length_relative_difference=abs(new["tether_length"]
                                                      / ref["tether_length"] - 1.0),
                daughter_radius_relative_difference=abs(new["daughter_radius"]
                                                        / ref["daughter_radius"] - 1.0))


def markdown(res):
    s = res["summary"]
    lines = ["The Fig. 1 run (Delta = 0.97, Bo = 490, prolate start, tol 5e-6, filter order "
             "16) to t = 1 with each time integrator, in turn on one machine"
             + (" with a busy process on the other core" if res["busy"] else "") + ".", ""]
    lines.insert(1, "Load average (1, 5, 15 min) before: "
                 + ", ".join(f"{x:.1f}" for x in res["load_average_before"])
                 + "; after: " + ", ".join(f"{x:.1f}" for x in res["load_average_after"])
                 + f" on {res['cores']} cores.")
    keys = ("scheme", "wall_seconds", "cpu_seconds", "steps", "rejected", "max_n_grid",
            "velocity", "area_drift", "volume_drift", "max_divergence")
    lines += markdown_table(
        ["scheme", "wall s", "CPU s", "steps", "rejected", "N (max)", "U(1)", "area drift",
         "volume drift", "max div_s u"], [[r[k] for k in keys] for r in res["runs"]],
        formats=[None, ".0f", ".0f", None, None, None, ".6f", ".1e", ".1e", ".0e"])
    lines += ["", f"Median wall time ratio ros2 / ros34pw2: "
              f"{s['wall_ratio_ros2_over_ros34pw2']:.2f}; U(1) differs by "
              f"{s['velocity_relative_difference']:.1e} (relative), r by "
              f"{s['tether_radius_relative_difference']:.1e}, L by "
              f"{s['tether_length_relative_difference']:.1e}, R2 by "
              f"{s['daughter_radius_relative_difference']:.1e}.", ""]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--md", default=None)
    ap.add_argument("--pairs", type=int, default=1)
    ap.add_argument("--workdir", default=None, help="where the run files go (default: "
                    "beside --out, in fig1_schemes_runs/)")
    ap.add_argument("--busy", action="store_true")
    args = ap.parse_args(argv)
    if args.pairs < 1:
        ap.error(f"--pairs must be at least 1, got {args.pairs}")
    work = Path(args.workdir or Path(args.out).with_name("fig1_schemes_runs"))
    work.mkdir(parents=True, exist_ok=True)
    load_before = list(os.getloadavg())
    busy = None
    if args.busy:
        busy = subprocess.Popen([sys.executable, "-c", BUSY], env=environment(1))
    rows = []
    try:
        for k in range(args.pairs):
            for scheme in SCHEMES:
                row = one_run(scheme, work / f"{scheme}.h5")
                print(f"[fig1_schemes] {scheme}: {row['wall_seconds']:.0f} s wall, "
                      f"{row['steps']} steps, U(1) = {row['velocity']:.8f}",
                      file=sys.stderr, flush=True)
                rows.append(row)
    finally:
        if busy is not None:
            busy.kill()
            busy.wait()
    res = dict(version=code_version(), busy=bool(args.busy), pairs=args.pairs,
               case=" ".join(CASE), load_average_before=load_before,
               load_average_after=list(os.getloadavg()), cores=os.cpu_count(), runs=rows,
               summary=summary(rows))
    write_json_and_markdown(res, args.out, args.md, markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())
