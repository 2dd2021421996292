"""The run loop: advance a :class:`~tether.evolve.record.RunRecord` to its end time or to
stationarity, taking snapshots, reporting progress and writing checkpoints."""
import time

import numpy as np

from .. import scene
from .initial import initial_state
from .record import HISTORY, RunRecord, default_snapshot_times, snapshot
from .settings import EvolveSettings
from .stepper import Evolver


def run(record, progress=None, checkpoint=None, checkpoint_seconds=60.0):
    """Advance ``record`` to t_end (or stationarity); returns the evolver at the end."""
    ev = start_evolver(record, progress)
    t0 = time.perf_counter() - record.wall_seconds
    ev.wall0 = t0
    last_ck = time.perf_counter()
    last_print = 0.0
    times = record.snapshot_times
    st = ev.state

    def take_snapshots():
        while record.next_snapshot < len(times) and st.t >= times[record.next_snapshot] - 1e-12:
            record.snapshots.append(snapshot(ev))
            record.next_snapshot += 1

    take_snapshots()
    t_end = record.t_end
    while not _stops(record, st, t0):
        # land on snapshot times
        lim = t_end
        if record.next_snapshot < len(times):
            lim = min(lim, times[record.next_snapshot])
        ev.step(lim)
        take_snapshots()
        record.wall_seconds = time.perf_counter() - t0
        record.max_div, record.area_drift, record.volume_drift = (ev.max_div, ev.area_drift,
                                                                  ev.volume_drift)
        now = time.perf_counter()
        if progress and (now - last_print > 2.0 or st.steps < 3):
            progress(progress_line(ev, record.wall_seconds))
            last_print = now
        if checkpoint and now - last_ck > checkpoint_seconds:
            checkpoint(record, ev)
            last_ck = now
    finish(record, ev, t0)
    return ev


def start_evolver(record, progress=None):
    """The :class:`Evolver` at the record's state, its history the record's (a resumed
    record's last row is the state's diagnostics already)."""
    s = record.settings
    ev = Evolver(record.delta, record.bond, record.state, s, progress,
                 allow_sphere=s.gauge == "mean")
    ev.history = record.history if record.history["time"] else ev.history
    ev.max_div, ev.area_drift, ev.volume_drift = (record.max_div, record.area_drift,
                                                  record.volume_drift)
    resumed = bool(record.history["time"])
    if resumed:
        # the current state's diagnostics are already the last history row
        hist = {k: list(v) for k, v in record.history.items()}
        ev.frame()
        ev.history = hist
    else:
        ev.frame()
    record.history = ev.history
    return ev


def _stops(record, st, t0):
    """Whether the run ends before another step: t_end reached, stationary (without
    t_end), or a cap."""
    s, t_end = record.settings, record.t_end
    if np.isfinite(t_end) and st.t >= t_end * (1 - 1e-12):
        return True
    if not np.isfinite(t_end) and st.stat_count >= s.stat_steps:
        record.stationary = True
        return True
    return st.steps >= s.max_steps or time.perf_counter() - t0 > s.max_wall


def progress_line(ev, wall_seconds):
    """The progress line of the evolver ``ev`` after a step."""
    st, d = ev.state, ev.last_diag
    return (f"t = {st.t:.6g}  dt = {st.dt:.3e}  U = {d['velocity']:.8g}  "
            f"area drift {ev.history['area_rel_error'][-1]:+.2e}  sigma/|U| "
            f"{d['sigma'] / max(abs(d['velocity']), 1.0):.2e}  shape rate "
            f"{d['shape_rate']:.1e}/t  N = {st.N}  "
            f"steps {st.steps} (+{st.rejected} rejected)  {wall_seconds:.0f} s")


def finish(record, ev, t0):
    """The record's end: stationary, wall time, complete, the final snapshot."""
    st, t_end = ev.state, record.t_end
    record.stationary = bool(st.stat_count >= record.settings.stat_steps)
    record.wall_seconds = time.perf_counter() - t0
    # complete: t_end reached, or (without t_end) stationary; a cap leaves it incomplete
    record.complete = bool(st.t >= t_end * (1 - 1e-12)) if np.isfinite(t_end) \
        else record.stationary
    if not record.snapshots or record.snapshots[-1]["time"] != st.t:
        record.snapshots.append(snapshot(ev))


def evolve(delta, bond, initial="prolate", t_end=np.inf, settings=None, progress=None,
           snapshot_times=None, allow_sphere=False):
    """Run from an initial shape; returns (record, evolver).  ``initial``: "prolate",
    "sphere" (with settings.gauge = "mean"), a path to an HDF5 file, or (r, z) grid arrays."""
    settings = settings or EvolveSettings()
    scene.check_case(delta, bond, allow_sphere or settings.gauge == "mean")
    t_end = float(t_end) if t_end is not None else np.inf
    rec = new_record(delta, bond, initial, t_end, settings, snapshot_times)
    ev = run(rec, progress=progress)
    return rec, ev


def new_record(delta, bond, initial, t_end, settings, snapshot_times=None):
    """A :class:`RunRecord` at its initial shape (:func:`tether.evolve.initial.initial_state`
    of ``initial``), with an empty history; ``snapshot_times`` by default
    :func:`~tether.evolve.record.default_snapshot_times`."""
    state = initial_state(delta, initial, settings)
    return RunRecord(delta=float(delta), bond=float(bond),
                     initial=initial if isinstance(initial, str) else "arrays",
                     t_end=t_end, settings=settings, state=state,
                     history={k: [] for k in HISTORY},
                     snapshot_times=list(snapshot_times) if snapshot_times is not None
                     else default_snapshot_times(t_end))

