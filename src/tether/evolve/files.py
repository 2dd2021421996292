"""The HDF5 file of a time-dependent run (final or checkpoint).

Layout: root attributes (``format`` = ``tether-evolve-1``, the case, the settings as
JSON, counters, and for a final file the measurements of the last state under the names
``tether steady`` writes), groups ``history/<column>``, ``snapshots/<k>`` (datasets s, r,
z, tension and the grid values; attributes time, z_offset) and ``state`` (the grid
values r, z and the counters: what a resumed run starts from).
"""
import json
from dataclasses import asdict

import h5py
import numpy as np

from .. import scene
from ..atomic import atomic_output
from ..hdf5 import content_digest, file_problem, write_run_attrs_history_snapshots
from ..version import code_version
from .record import HISTORY, RunRecord, measurements
from .settings import EvolveSettings, EvolveState

FORMAT = "tether-evolve-1"
#: what :func:`write_record` always writes, final file or checkpoint
ALWAYS_ATTRS = ("format", "delta", "bo", "initial", "t_end", "complete", "checkpoint",
                "settings", "version", "wall_seconds", "final_time", "steps", "n_grid")
ALWAYS_NODES = ("history/time", "snapshots", "state/r", "state/z")
#: what records how and when a run was made rather than what it computed
PROVENANCE_ATTRS = ("wall_seconds", "version")
PROVENANCE_DATASETS = ("history/wall",)


def record_problem(path):
    """Why ``path`` is not a complete ``tether evolve`` file (final or checkpoint) of this
    format, in a few words (``None`` if it is one): not a readable HDF5 file (truncated,
    damaged, missing), another format or another version of it, or lacking what
    :func:`write_record` always writes (:func:`tether.hdf5.file_problem`)."""
    return file_problem(path, FORMAT, "tether evolve", ALWAYS_ATTRS, ALWAYS_NODES)


def science_digest(path):
    """SHA-256 of a run file's content less its provenance (:func:`tether.hdf5.content_digest`):
    the same for two runs of one case, and for a resumed run and the uninterrupted one."""
    return content_digest(path, PROVENANCE_ATTRS, PROVENANCE_DATASETS)


def write_record(path, record, ev=None, final=True, extra=None):
    """Write the run atomically (:func:`tether.atomic.atomic_output`)."""
    st = record.state
    attrs = dict(format=FORMAT, delta=record.delta, bo=record.bond, initial=record.initial,
                 t_end=record.t_end, complete=bool(record.complete and final),
                 checkpoint=not final,
                 settings=json.dumps(asdict(record.settings)), version=code_version(),
                 wall_seconds=record.wall_seconds, final_time=st.t,
                 stationary=bool(record.stationary), area_drift=record.area_drift,
                 volume_drift=record.volume_drift, max_surface_divergence=record.max_div,
                 max_surface_divergence_gl=float(max(record.history.get(
                     "max_divergence_gl", [0.0]) or [0.0])),
                 steps=st.steps, rejected_steps=st.rejected, n_grid=st.N)
    if ev is not None and final:
        d = ev.last_diag
        m = measurements(ev)
        U = d["velocity"]
        attrs.update(velocity=U, area_rel_error=abs(d["area"] / ev.area0 - 1.0),
                     volume_rel_error=abs(d["volume"] / scene.VOLUME - 1.0),
                     residual=d["rigid_residual"] / max(abs(U), 1e-300) if record.bond > 0
                     else d["rigid_residual"],
                     sigma=d["sigma"], shape_rate=d["shape_rate"],
                     n_nodes=int(ev.frame().B.M),
                     bending_energy=d["bending_energy"], meridian_length=d["length"],
                     centroid=st.z_offset + d["zc"])
        for k, v in m.items():
            attrs[k] = v
    if extra:
        attrs.update(extra)
    with atomic_output(path) as tmp, h5py.File(tmp, "w") as f:
        write_run_attrs_history_snapshots(
            f, attrs, record, 4, ("z_offset",),
            ("s", "r", "z", "tension", "grid_r", "grid_z", "grid_gamma"))
        g = f.create_group("state")
        for k in ("r", "z"):
            g.create_dataset(k, data=getattr(st, k))
        for k in ("t", "dt", "z_offset", "steps", "rejected", "stat_count"):
            g.attrs[k] = getattr(st, k)
        if st.fit_weights is not None:
            g.create_dataset("fit_weights", data=st.fit_weights)
            g.attrs["fit_weights_step"] = st.fit_weights_step
            g.attrs["fit_weights_grid"] = st.fit_weights_grid


def read_record(path):
    """A :class:`RunRecord` from an evolve file (final or checkpoint)."""
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT:
            raise ValueError(f"{path} is not a tether evolve file")
        a = f.attrs
        settings = EvolveSettings(**json.loads(a["settings"]))
        g = f["state"]
        st = EvolveState(r=g["r"][()], z=g["z"][()], t=float(g.attrs["t"]),
                         dt=float(g.attrs["dt"]), z_offset=float(g.attrs["z_offset"]),
                         steps=int(g.attrs["steps"]), rejected=int(g.attrs["rejected"]),
                         stat_count=int(g.attrs["stat_count"]))
        if "fit_weights" in g:
            st.fit_weights = g["fit_weights"][()]
            st.fit_weights_step = int(g.attrs["fit_weights_step"])
            st.fit_weights_grid = int(g.attrs["fit_weights_grid"])
        n_rows = len(f["history"]["time"])
        hist = {k: list(f["history"][k][()]) if k in f["history"] else [np.nan] * n_rows
                for k in HISTORY}
        sg = f["snapshots"]
        snaps = []
        for name in sorted(sg):
            gg = sg[name]
            d = {k: gg[k][()] for k in gg}
            d["time"] = float(gg.attrs["time"])
            d["z_offset"] = float(gg.attrs["z_offset"])
            snaps.append(d)
        rec = RunRecord(delta=float(a["delta"]), bond=float(a["bo"]),
                        initial=str(a["initial"]), t_end=float(a["t_end"]),
                        settings=settings, state=st, history=hist, snapshots=snaps,
                        snapshot_times=list(sg.attrs["times"]),
                        next_snapshot=int(sg.attrs["next"]),
                        wall_seconds=float(a["wall_seconds"]),
                        max_div=float(a["max_surface_divergence"]),
                        area_drift=float(a["area_drift"]),
                        volume_drift=float(a["volume_drift"]),
                        stationary=bool(a["stationary"]), complete=bool(a["complete"]))
    return rec
