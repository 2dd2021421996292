"""One time-dependent hard case: `tether evolve` from the prolate spheroid, outcome recorded.

Usage: python benchmarks/evolve_hard.py --delta D --bo B --t-end T --max-wall S --tol TOL
           [--dt-max DT] [--filter-order P] --max-grid N --out RUN.h5 --status STATUS.json

Without --dt-max the step has no cap; --filter-order is passed on to `tether evolve`
(its default, 36, when not given).

Runs the command line (so the hard case exercises exactly what a user runs) and writes a
status file whatever happens: ``outcome`` is ``complete`` (T reached), ``capped`` (the
wall-time cap stopped it; RUN.h5 holds the state reached, complete = False) or
``failed`` (the solver stopped with a diagnosis; the reason is the last line of its
stderr; no RUN.h5).  A failure is a result here, not an error of the workflow.
"""
import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from tether.atomic import atomic_output
from tether.threads import environment

OUTCOMES = {0: "complete", 4: "capped", 3: "failed"}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    for name in ("--delta", "--bo", "--t-end", "--max-wall", "--tol"):
        ap.add_argument(name, type=float, required=True)
    ap.add_argument("--dt-max", type=float, default=None)
    ap.add_argument("--filter-order", type=int, default=None)
    ap.add_argument("--max-grid", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--status", required=True)
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.exists():
        out.unlink()      # a stale result must not pass for this run's
    cmd = ["tether", "evolve", "--delta", f"{args.delta:g}", "--bo", f"{args.bo:g}",
           "--initial", "prolate", "--t-end", f"{args.t_end:g}", "--out", str(out),
           "--tol", f"{args.tol:g}", "--max-grid", str(args.max_grid),
           "--max-wall", f"{args.max_wall:g}", "--threads", "1"]
    if args.dt_max is not None:
        cmd += ["--dt-max", f"{args.dt_max:g}"]
    if args.filter_order is not None:
        cmd += ["--filter-order", str(args.filter_order)]
    t0 = time.perf_counter()
    lines = []
    # progress lines are passed through as they come (the log shows the run's state)
    with subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True, bufsize=1,
                          env=environment(1)) as proc:
        for line in proc.stderr:
            sys.stderr.write(line)
            sys.stderr.flush()
            if line.strip():
                lines = (lines + [line.rstrip()])[-20:]
    seconds = time.perf_counter() - t0
    outcome = OUTCOMES.get(proc.returncode, "error")
    if outcome == "error":
        # bad arguments or a crash: that is a bug of the workflow, not a hard-case result
        raise SystemExit(f"tether evolve exited with {proc.returncode}: "
                         f"{lines[-1] if lines else ''}")
    reason = "" if outcome == "complete" else (lines[-1] if lines else "")
    status = dict(delta=args.delta, bo=args.bo, t_end=args.t_end, outcome=outcome,
                  exit_code=proc.returncode, reason=reason, seconds=seconds,
                  file=str(out) if out.exists() else "", command=" ".join(cmd))
    with atomic_output(args.status) as tmp:
        tmp.write_text(json.dumps(status, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
