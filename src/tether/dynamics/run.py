"""The panel run loop: advance a :class:`~tether.dynamics.record.PanelRecord` to its end
time or to stationarity, taking snapshots, reporting progress and writing checkpoints;
and the start of a run from a spheroid, a stationary state or another run."""
import time

import numpy as np

from ..evolve.record import default_snapshot_times
from . import handover
from .record import HISTORY, PanelRecord, history_row, snapshot
from .stepper import PanelStepper


def start(delta, bond, initial, settings, progress=None):
    """A :class:`PanelStepper` at the initial state ``initial``: "prolate", a path to a
    ``tether steady`` file, to a grid run of ``tether evolve`` (its final state: a
    hand-over) or to a panel run (its last level)."""
    from ..evolve.files import FORMAT as GRID_FORMAT
    from ..evolve.files import read_record
    from ..steady.files import FORMAT as STEADY_FORMAT
    from ..steady.files import read_state
    from .files import FORMAT as PANEL_FORMAT
    from .files import read_run
    if initial == "prolate":
        mesh, X = handover.from_spheroid(delta, settings)
        return PanelStepper(delta, bond, mesh, X, settings=settings, progress=progress)
    import h5py
    with h5py.File(initial, "r") as f:
        fmt = f.attrs.get("format")
    if fmt == STEADY_FORMAT:
        mesh, X = handover.from_steady_state(read_state(initial))
        return PanelStepper(delta, bond, mesh, X, settings=settings, progress=progress)
    if fmt == GRID_FORMAT:
        mesh, X, rate, t0, front = handover.from_evolve_record(read_record(initial),
                                                               settings)
        return PanelStepper(delta, bond, mesh, X, t0=t0, settings=settings, front=front,
                            progress=progress, rate=rate)
    if fmt == PANEL_FORMAT:
        _, levels, _ = read_run(initial)
        lv = levels[-1]
        return PanelStepper(delta, bond, lv.mesh, lv.X, t0=lv.t, settings=settings,
                            front=lv.front, progress=progress)
    raise ValueError(f"{initial} has format {fmt!r}")


def new_record(delta, bond, initial, t_end, settings, t0=0.0, snapshot_times=None):
    times = (default_snapshot_times(t_end) if snapshot_times is None
             else list(snapshot_times))
    return PanelRecord(delta=float(delta), bond=float(bond), initial=initial,
                       t_end=float(t_end), settings=settings,
                       history={k: [] for k in HISTORY},
                       snapshot_times=[t for t in times if t >= t0 - 1e-12])


def run(record, stepper, progress=None, checkpoint=None, checkpoint_seconds=60.0,
        max_wall=np.inf, max_steps=10 ** 9):
    """Advance ``record`` with ``stepper`` to t_end (or stationarity, or a cap)."""
    t0 = time.perf_counter() - record.wall_seconds
    last_ck = last_print = time.perf_counter()
    times = record.snapshot_times

    def take_snapshots():
        # between levels by the BDF interpolant: landing on every snapshot time would cut
        # the steps short, and a high-order BDF must not follow a short step by a long one
        while (record.next_snapshot < len(times)
               and stepper.t >= times[record.next_snapshot] - 1e-12):
            t_snap = times[record.next_snapshot]
            record.snapshots.append(snapshot(stepper, stepper.interpolate(t_snap)))
            record.next_snapshot += 1

    take_snapshots()
    t_end = record.t_end
    steps = 0
    while True:
        if np.isfinite(t_end) and stepper.t >= t_end * (1 - 1e-12):
            break
        if stepper.stationary:
            break
        if steps >= max_steps or time.perf_counter() - t0 > max_wall:
            break
        rec = stepper.step(t_end)
        steps += 1
        record.wall_seconds = time.perf_counter() - t0
        for k, v in history_row(stepper, rec, record.wall_seconds).items():
            record.history[k].append(v)
        take_snapshots()
        now = time.perf_counter()
        if progress and (now - last_print > 5.0 or steps < 3):
            d = stepper.diagnostics[-1]
            progress(f"t = {stepper.t:.6g}  dt = {rec.dt:.3e} (order {rec.order})  "
                     f"U = {d['centroid_velocity']:.8g}  co-moving/|U| "
                     f"{d['comoving'] / max(abs(d['velocity']), 1.0):.2e}  shape rate "
                     f"{d['shape_rate']:.1e}/t  panels {d['panels']}  steps "
                     f"{len(record.history['time'])} (+{stepper.rejected} rejected)  "
                     f"{record.wall_seconds:.0f} s")
            last_print = now
        if checkpoint and now - last_ck > checkpoint_seconds:
            checkpoint(record, stepper)
            last_ck = now
    record.stationary = bool(stepper.stationary)
    record.wall_seconds = time.perf_counter() - t0
    record.complete = bool(stepper.t >= t_end * (1 - 1e-12)) if np.isfinite(t_end) \
        else record.stationary
    if not record.snapshots or record.snapshots[-1]["time"] != stepper.t:
        record.snapshots.append(snapshot(stepper))
    return stepper
