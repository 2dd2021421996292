"""``tether evolve --discretisation panels``: the implicit BDF stepper on the stationary
solver's collocation panels (:mod:`tether.dynamics`).

Starts from 'prolate', a ``tether steady`` file, a grid run of ``tether evolve`` (its final
state: the hand-over of a run that formed its tether on the Fourier grid) or a panel run
(its last level).  Output: :mod:`tether.dynamics.files` (history and snapshots as in a grid
run, the measurements of the final level under the names ``tether steady`` writes).
Checkpoints, ``--resume`` and the exit statuses as for the grid (:mod:`tether.cli.evolve`):
0 done, 2 bad input, 3 the stepper failed (nothing written at OUT), 4 a cap was reached
(OUT written with complete = False, continued with --resume).
"""
import sys
import time
from dataclasses import replace
from pathlib import Path

from .common import InputError, exit_status_of_run, set_threads

#: options of the Fourier-grid stepper only (their defaults are applied by tether.cli.evolve)
GRID_ONLY = ("grid", "max_grid", "filter_order", "scheme", "deflate_every", "pressure_gauge")


def check_arguments(args):
    given = [f"--{name.replace('_', '-')}" for name in GRID_ONLY
             if getattr(args, name, None) is not None]
    if given:
        raise InputError(f"{', '.join(given)} appl{'ies' if len(given) == 1 else 'y'} to "
                         f"--discretisation grid only")


def run(args, initial):
    check_arguments(args)

    from ..dynamics.files import read_run, write_run
    from ..dynamics.run import new_record, run as run_record, start
    from ..dynamics.stepper import PanelSettings, PanelStepError, PanelStepper
    from ..steady.files import read_attrs

    set_threads(args.threads)

    def progress(msg):
        if not args.quiet:
            print(f"[tether evolve] {msg}", file=sys.stderr, flush=True)

    out = Path(args.out)
    partial = out.with_name(out.name + ".partial")
    t_end = float(args.t_end) if args.t_end is not None else float("inf")
    source = None
    if args.resume:
        if partial.exists():
            source = partial
        elif out.exists():
            if bool(read_attrs(out).get("complete", True)):
                raise ValueError(f"--resume: {out} is a complete run; nothing to resume")
            source = out
    settings = PanelSettings(tol=args.tol, stat_tol=args.stat_tol, stat_rate=args.stat_rate,
                             mesh_tol=args.mesh_tol, max_panels=args.max_panels,
                             max_order=args.max_order)
    if args.dt_max is not None:
        settings = replace(settings, dt_max=args.dt_max)
    if source is not None:
        try:
            record, levels, counters = read_run(source)
        except (OSError, KeyError, ValueError) as exc:
            raise ValueError(f"--resume: cannot read the checkpoint {source} ({exc})")
        mism = [name for name, a, b in (("--delta", record.delta, args.delta),
                                        ("--bo", record.bond, args.bo),
                                        ("--t-end", record.t_end, t_end)) if not a == b]
        if record.initial != initial:
            mism.append("--initial")
        if mism:
            raise ValueError(f"--resume: the checkpoint {source} was made with different "
                             f"{', '.join(mism)}; remove it or drop --resume")
        stepper = PanelStepper.resume(args.delta, args.bo, levels, counters,
                                      record.settings, progress)
        progress(f"resuming from {source} at t = {stepper.t:.6g} "
                 f"({len(record.history['time'])} steps)")
    else:
        try:
            stepper = start(args.delta, args.bo, initial, settings, progress)
        except (OSError, KeyError) as exc:
            raise ValueError(f"--initial {initial}: cannot read a shape ({exc})")
        record = new_record(args.delta, args.bo, initial, t_end, settings, stepper.t,
                            args.snapshots)

    def checkpoint(rec, st):
        write_run(partial, rec, st, final=False)

    t0 = time.perf_counter()
    try:
        run_record(record, stepper, progress=progress, checkpoint=checkpoint,
                   checkpoint_seconds=args.checkpoint_seconds, max_wall=args.max_wall,
                   max_steps=args.max_steps)
    except PanelStepError as exc:
        print(f"tether evolve: no output written: {exc}. The last checkpoint (if any) is "
              f"{partial}.", file=sys.stderr)
        return 3
    write_run(out, record, stepper, final=True)
    if partial.exists():
        partial.unlink()
    d = stepper.diagnostics[-1] if stepper.diagnostics else {}
    progress(f"wrote {out}: t = {stepper.t:.6g}, stationary {record.stationary}, "
             f"U = {d.get('centroid_velocity', float('nan')):.10g}, "
             f"{time.perf_counter() - t0:.1f} s")
    return exit_status_of_run(record, out, t_end)
