"""What a panel run records: the history columns, snapshots, the measurements of a level.

The history uses the column names of the grid stepper's files (:mod:`tether.evolve.record`)
where the quantity is the same (``velocity`` is the centroid velocity in both), so that the
figures read either kind of run.
"""
from dataclasses import dataclass, field

import numpy as np

from ..analysis.measure import measure, profile_from_state
from ..steady.files import profile_arrays
from .handover import to_steady_state

HISTORY = ("time", "velocity", "frame_velocity", "centroid", "length", "min_radius",
           "area_rel_error", "volume_rel_error", "dt", "order", "sigma", "shape_rate",
           "comoving", "dilation", "panels", "newton", "krylov_products", "rejected",
           "wall")


@dataclass
class PanelRecord:
    """Everything a panel run's file holds (and a checkpoint needs to resume)."""

    delta: float
    bond: float
    initial: str
    t_end: float
    settings: object
    history: dict = field(default_factory=lambda: {k: [] for k in HISTORY})
    snapshots: list = field(default_factory=list)
    snapshot_times: list = field(default_factory=list)
    next_snapshot: int = 0
    wall_seconds: float = 0.0
    stationary: bool = False
    complete: bool = False


def history_row(stepper, rec, wall):
    """One history row of the stepper's newest level (``rec`` its StepRecord)."""
    d = stepper.diagnostics[-1]
    lv = stepper.level
    return dict(time=lv.t, velocity=d["centroid_velocity"], frame_velocity=d["velocity"],
                centroid=d["centroid"], length=d["length"], min_radius=d["neck_radius"],
                area_rel_error=d["area_rel_error"], volume_rel_error=d["volume_rel_error"],
                dt=rec.dt, order=rec.order, sigma=d["sigma"], shape_rate=d["shape_rate"],
                comoving=d["comoving"], dilation=d["dilation"], panels=lv.mesh.n_panels,
                newton=rec.newton, krylov_products=rec.products, rejected=rec.rejected,
                wall=wall)


def steady_view(stepper, level=None):
    """The newest (or given) level as a :class:`tether.steady.state.SteadyState`."""
    lv = stepper.level if level is None else level
    return to_steady_state(stepper.delta, stepper.bond, lv.mesh, lv.X)


def snapshot(stepper, level=None):
    """Shape and tension along the meridian of the newest (or given) level, in the lab
    frame."""
    lv = stepper.level if level is None else level
    prof = profile_arrays(steady_view(stepper, lv))
    return dict(time=lv.t, s=prof["s"], r=prof["r"], z=prof["z"] + lv.front,
                tension=prof["tension"], front=lv.front)


def measurements(stepper):
    """:func:`tether.analysis.measure.measure` quantities of the newest level."""
    return measure(profile_from_state(steady_view(stepper)))


def as_arrays(history):
    return {k: np.asarray(v, dtype=float) for k, v in history.items()}
