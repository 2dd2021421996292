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
import time
from dataclasses import replace
from pathlib import Path

from .common import InputError, end_time, exit_status_of_run, progress_printer, \
    run_with_checkpoints, set_threads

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

    from ..dynamics.files import write_run
    from ..dynamics.run import run as run_record
    from ..dynamics.stepper import PanelStepError

    set_threads(args.threads)
    progress = progress_printer("tether evolve", args.quiet)
    out = Path(args.out)
    t_end = end_time(args.t_end)
    resumed = resumed_run(args, initial, t_end, progress) if args.resume else None
    record, stepper = resumed or new_run(args, initial, t_end, progress)
    t0 = time.perf_counter()
    done = run_with_checkpoints(
        out, record, write_run, PanelStepError,
        lambda checkpoint: run_record(record, stepper, progress=progress,
                                      checkpoint=checkpoint,
                                      checkpoint_seconds=args.checkpoint_seconds,
                                      max_wall=args.max_wall, max_steps=args.max_steps))
    if done is None:
        return 3
    d = stepper.diagnostics[-1] if stepper.diagnostics else {}
    progress(f"wrote {out}: t = {stepper.t:.6g}, stationary {record.stationary}, "
             f"U = {d.get('centroid_velocity', float('nan')):.10g}, "
             f"{time.perf_counter() - t0:.1f} s")
    return exit_status_of_run(record, out, t_end)


def panel_settings(args):
    """The :class:`~tether.dynamics.stepper.PanelSettings` of a new panel run."""
    from ..dynamics.stepper import PanelSettings

    settings = PanelSettings(tol=args.tol, stat_tol=args.stat_tol, stat_rate=args.stat_rate,
                             mesh_tol=args.mesh_tol, max_panels=args.max_panels,
                             max_order=args.max_order)
    if args.dt_max is not None:
        settings = replace(settings, dt_max=args.dt_max)
    return settings


def new_run(args, initial, t_end, progress):
    """(record, stepper) of a new panel run at its initial shape."""
    from ..dynamics.run import new_record, start

    settings = panel_settings(args)
    try:
        stepper = start(args.delta, args.bo, initial, settings, progress)
    except (OSError, KeyError) as exc:
        raise ValueError(f"--initial {initial}: cannot read a shape ({exc})")
    record = new_record(args.delta, args.bo, initial, t_end, settings, stepper.t,
                        args.snapshots)
    return record, stepper


def resumed_run(args, initial, t_end, progress):
    """(record, stepper) of the panel run to continue (:mod:`tether.evolve.resume`), or
    ``None`` when there is nothing to resume."""
    from ..dynamics.files import read_run
    from ..dynamics.stepper import PanelStepper
    from ..evolve.resume import check_same_run, read_checkpoint, resume_source

    source = resume_source(args.out)
    if source is None:
        return None
    record, levels, counters = read_checkpoint(source, read_run)
    check_same_run(record, source, args.delta, args.bo, t_end, initial)
    stepper = PanelStepper.resume(args.delta, args.bo, levels, counters, record.settings,
                                  progress)
    progress(f"resuming from {source} at t = {stepper.t:.6g} "
             f"({len(record.history['time'])} steps)")
    return record, stepper
