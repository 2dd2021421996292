"""The Fig. 1 run to t = 1 in each pressure gauge of the time stepper, in turn on one machine.

Usage: python benchmarks/fig1_pressure_gauge.py --out OUT.json [--md OUT.md]
           [--variants fit,fit:0,rear,none] [--workdir DIR]

The command of rule `evolve_fig1` with the Fig. 1 settings (Delta = 0.97, Bo = 490 from
the prolate spheroid, --scheme ros34pw2 --tol 5e-6 --filter-order 16 --t-end 1, the nine
snapshot times of config/config.yaml, one thread: OMP_NUM_THREADS=1 and its kin set in
the child's environment as the workflow sets them) is run once per variant, in turn, each
as a fresh process: a variant is a --pressure-gauge, with ":K" for --deflate-every K (the
stage matrix's correction on W's positive modes; default: the scheme's, every 10 steps);
CPU seconds are the operating system's user + system time of the finished child (the
wall time is recorded too, but on a shared machine only the CPU time measures the run).

Recorded per run: CPU and wall seconds, accepted and rejected steps, the largest N, U(1),
the area and volume drifts, max div_s u, the tether's r, L, R2 at t = 1; and from the run's
history, per window of time, the steps taken, their median, the largest N and the largest
spectral tail (what limits the steps where).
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
from tether.atomic import write_json_and_markdown

SNAPSHOTS = "0.0,0.004,0.016,0.04,0.1,0.2,0.4,0.7,1.0"
CASE = ["--delta", "0.97", "--bo", "490", "--initial", "prolate", "--t-end", "1",
        "--tol", "5e-6", "--filter-order", "16", "--scheme", "ros34pw2", "--threads", "1",
        "--quiet", "--snapshots", SNAPSHOTS]
WINDOWS = (0.0, 0.01, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                    "NUMBA_NUM_THREADS")


def one_run(variant, out):
    gauge, _, deflate = variant.partition(":")
    extra = ["--deflate-every", deflate] if deflate else []
    env = {**os.environ, **{k: "1" for k in THREAD_VARIABLES}}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(["tether", "evolve", *CASE, "--pressure-gauge", gauge, *extra,
                    "--out", str(out)], env=env, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    with h5py.File(out, "r") as f:
        a = f.attrs
        h = {k: f["history"][k][()] for k in ("time", "dt", "n_grid", "tail")}
        row = dict(variant=variant, gauge=gauge,
                   deflate_every=int(deflate) if deflate else None,
                   cpu_seconds=cpu, wall_seconds=wall,
                   steps=int(a["steps"]), rejected=int(a["rejected_steps"]),
                   max_n_grid=int(np.max(h["n_grid"])), velocity=float(a["velocity"]),
                   area_drift=float(a["area_drift"]), volume_drift=float(a["volume_drift"]),
                   max_divergence=float(a["max_surface_divergence"]),
                   tether_radius=float(a["tether_radius"]),
                   tether_length=float(a["tether_length"]),
                   daughter_radius=float(a["daughter_radius"]))
    t, dt = h["time"][1:], h["dt"][1:]
    windows = []
    for lo, hi in zip(WINDOWS[:-1], WINDOWS[1:]):
        m = (t > lo) & (t <= hi + 1e-12)
        windows.append(dict(t=[lo, hi], steps=int(np.sum(m)),
                            median_dt=float(np.median(dt[m])) if np.any(m) else None,
                            max_n_grid=int(np.max(h["n_grid"][1:][m])) if np.any(m) else None,
                            max_tail=float(np.max(h["tail"][1:][m])) if np.any(m) else None))
    row["windows"] = windows
    return row


def markdown(res):
    lines = ["The Fig. 1 run (Delta = 0.97, Bo = 490, prolate start, ros34pw2, tol 5e-6, "
             "filter order 16, nine snapshot times) to t = 1 in each pressure gauge, in turn, "
             "one thread (`benchmarks/fig1_pressure_gauge.py`, " + res["version"] + ").",
             "Load average (1, 5, 15 min) before: "
             + ", ".join(f"{x:.1f}" for x in res["load_average_before"]) + "; after: "
             + ", ".join(f"{x:.1f}" for x in res["load_average_after"])
             + f" on {res['cores']} cores.", "",
             "| pressure gauge | deflation of W's positive modes | CPU s | wall s | steps | "
             "rejected | N (max) | U(1) | "
             "area drift | volume drift | max div_s u |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in res["runs"]:
        defl = ("every 10 steps" if r["deflate_every"] is None else
                "never" if r["deflate_every"] == 0 else f"every {r['deflate_every']} steps")
        lines.append(f"| {r['gauge']} | {defl} | {r['cpu_seconds']:.0f} | "
                     f"{r['wall_seconds']:.0f} | "
                     f"{r['steps']} | {r['rejected']} | {r['max_n_grid']} | "
                     f"{r['velocity']:.6f} | {r['area_drift']:.1e} | {r['volume_drift']:.1e} | "
                     f"{r['max_divergence']:.0e} |")
    lines += ["", "Steps per window of time (median step, largest N, largest spectral tail):", "",
              "| t | " + " | ".join(r["variant"] for r in res["runs"]) + " |",
              "|---|" + "---|" * len(res["runs"])]
    for k, (lo, hi) in enumerate(zip(WINDOWS[:-1], WINDOWS[1:])):
        cells = []
        for r in res["runs"]:
            w = r["windows"][k]
            cells.append(f"{w['steps']} ({w['median_dt']:.1e}, {w['max_n_grid']}, "
                         f"{w['max_tail']:.0e})" if w["steps"] else "0")
        lines.append(f"| {lo:g}-{hi:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--md", default=None)
    ap.add_argument("--variants", default="fit,fit:0,rear,none")
    ap.add_argument("--workdir", default=None, help="where the run files go (default: "
                    "beside --out, in fig1_pressure_gauge_runs/)")
    args = ap.parse_args(argv)
    variants = [v for v in args.variants.split(",") if v]
    if not variants:
        ap.error("--variants must name at least one pressure gauge")
    work = Path(args.workdir or Path(args.out).with_name("fig1_pressure_gauge_runs"))
    work.mkdir(parents=True, exist_ok=True)
    load_before = list(os.getloadavg())
    rows = []
    for variant in variants:
        row = one_run(variant, work / f"{variant.replace(':', '_')}.h5")
        print(f"[fig1_pressure_gauge] {variant}: {row['cpu_seconds']:.0f} CPU s, "
              f"{row['steps']} steps, U(1) = {row['velocity']:.8f}", file=sys.stderr,
              flush=True)
        rows.append(row)
    res = dict(version=code_version(), case=" ".join(CASE), load_average_before=load_before,
               load_average_after=list(os.getloadavg()), cores=os.cpu_count(), runs=rows)
    write_json_and_markdown(res, args.out, args.md, markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())
