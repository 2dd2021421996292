"""The HDF5 file of a panel run (final or checkpoint).

Layout, shared with the grid stepper's files (:mod:`tether.evolve.files`) where the
content is the same: root attributes (``format`` = ``tether-evolve-panels-1``,
``discretisation`` = ``panels``, the case, the settings as JSON, counters, and for a final
file the measurements of the last level under the names ``tether steady`` writes),
groups ``history/<column>`` (:data:`tether.dynamics.record.HISTORY`), ``snapshots/<k>``
(datasets s, r, z, tension in the lab frame; attribute time) and ``state`` (the last
levels: ``level<i>/breaks``, ``level<i>/X`` with attributes t and front, newest last: what
a resumed run starts from, the BDF history included).
"""
import json
from dataclasses import asdict

import h5py
import numpy as np

from .. import scene
from ..atomic import atomic_output
from ..hdf5 import content_digest, file_problem, write_run_attrs_history_snapshots
from ..steady.collocation import Mesh
from ..steady.solve import independent_checks
from ..version import code_version
from .record import PanelRecord, measurements, steady_view
from .stepper import Level, PanelSettings

FORMAT = "tether-evolve-panels-1"
#: what records how and when a run was made, not what it computed (science_digest)
PROVENANCE_ATTRS = ("wall_seconds", "version")
PROVENANCE_DATASETS = ("history/wall",)
#: what write_run always writes (run_problem)
ALWAYS_ATTRS = ("format", "delta", "bo", "initial", "t_end", "complete", "settings",
                "final_time", "stationary", "steps")
ALWAYS_NODES = ("history/time", "snapshots", "state/level0/X", "state/level0/breaks",
                "state@dt", "state@order")


def run_problem(path):
    """Why ``path`` is not a complete panel run file (final or checkpoint) of this format,
    in a few words, or ``None`` (:func:`tether.hdf5.file_problem`)."""
    return file_problem(path, FORMAT, "tether evolve (panels)", ALWAYS_ATTRS, ALWAYS_NODES)


def science_digest(path):
    """SHA-256 of a run file's content less its provenance: the same for two runs of one
    case (:func:`tether.hdf5.content_digest`)."""
    return content_digest(path, PROVENANCE_ATTRS, PROVENANCE_DATASETS)


def write_run(path, record, stepper, final=True):
    """Write the run atomically (:func:`tether.atomic.atomic_output`)."""
    attrs = dict(format=FORMAT, discretisation="panels", delta=record.delta,
                 bo=record.bond, initial=record.initial, t_end=record.t_end,
                 complete=bool(record.complete and final), checkpoint=not final,
                 settings=json.dumps(asdict(record.settings)), version=code_version(),
                 wall_seconds=record.wall_seconds, final_time=stepper.t,
                 stationary=bool(record.stationary), steps=len(record.history["time"]),
                 rejected_steps=stepper.rejected, order=stepper.order)
    if final and stepper.diagnostics:
        d = stepper.diagnostics[-1]
        state = steady_view(stepper)
        checks = independent_checks(state)
        attrs.update(velocity=d["centroid_velocity"], frame_velocity=d["velocity"],
                     area_rel_error=abs(d["area_rel_error"]),
                     volume_rel_error=abs(d["volume_rel_error"]),
                     residual=checks["residual"], comoving=d["comoving"],
                     sigma=d["sigma"], shape_rate=d["shape_rate"],
                     n_nodes=checks["n_nodes"], panels=d["panels"],
                     meridian_length=d["length"], centroid=d["centroid"])
        attrs.update(measurements(stepper))
    with atomic_output(path) as tmp, h5py.File(tmp, "w") as f:
        write_run_attrs_history_snapshots(f, attrs, record, 3, ("front",),
                                          ("s", "r", "z", "tension"))
        st = f.create_group("state")
        st.attrs["dt"] = stepper.dt
        st.attrs["order"] = stepper.order
        st.attrs["stat_count"] = stepper.stat_count
        st.attrs["rejected"] = stepper.rejected
        for i, lv in enumerate(stepper.levels):
            g = st.create_group(f"level{i}")
            g.attrs["t"], g.attrs["front"], g.attrs["n"] = lv.t, lv.front, lv.mesh.n
            g.create_dataset("breaks", data=lv.mesh.breaks)
            g.create_dataset("X", data=lv.X)


def is_panel_run(path):
    try:
        with h5py.File(path, "r") as f:
            return f.attrs.get("format") == FORMAT
    except OSError:
        return False


def read_run(path):
    """(record, levels, counters) of a panel run file; ValueError if it is not one."""
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ValueError(f"{path} is not an HDF5 file ({exc})") from exc
    with f:
        a = f.attrs
        if a.get("format") != FORMAT:
            raise ValueError(f"{path} is not a panel run of tether evolve (format "
                             f"{a.get('format')!r})")
        settings = PanelSettings(**json.loads(a["settings"]))
        history = {k: list(f["history"][k][()]) for k in f["history"]}
        sg = f["snapshots"]
        snaps = []
        for name in sorted(sg):
            g = sg[name]
            snap = {k: g[k][()] for k in g}
            snap.update(time=float(g.attrs["time"]), front=float(g.attrs["front"]))
            snaps.append(snap)
        record = PanelRecord(delta=float(a["delta"]), bond=float(a["bo"]),
                             initial=str(a["initial"]), t_end=float(a["t_end"]),
                             settings=settings, history=history, snapshots=snaps,
                             snapshot_times=list(sg.attrs["times"]),
                             next_snapshot=int(sg.attrs["next"]),
                             wall_seconds=float(a["wall_seconds"]),
                             stationary=bool(a["stationary"]), complete=bool(a["complete"]))
        st = f["state"]
        levels = []
        for i in range(len(st)):
            g = st[f"level{i}"]
            levels.append(Level(float(g.attrs["t"]), Mesh(g["breaks"][()], int(g.attrs["n"])),
                                g["X"][()], float(g.attrs["front"])))
        counters = dict(dt=float(st.attrs["dt"]), order=int(st.attrs["order"]),
                        stat_count=int(st.attrs["stat_count"]),
                        rejected=int(st.attrs["rejected"]))
    return record, levels, counters


def check_case(record, delta, bond):
    if not (np.isclose(record.delta, delta) and np.isclose(record.bond, bond)):
        raise ValueError(f"the run is for Delta = {record.delta:g}, Bo = {record.bond:g}, "
                         f"not {delta:g}, {bond:g}")
    scene.check_case(delta, bond)
