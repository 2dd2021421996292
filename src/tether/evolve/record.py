"""What a run records: the history columns, snapshots, the measurements of the current
state, and the :class:`RunRecord` that the output file (and a checkpoint) holds.

The functions take an :class:`~tether.evolve.stepper.Evolver` (its ``state`` and
``frame()``).
"""
from dataclasses import dataclass, field

import numpy as np

from ..analysis.measure import Profile, measure
from .profiles import SpectralProfile
from .settings import EvolveSettings, EvolveState

HISTORY = ("time", "velocity", "centroid", "length", "min_radius", "bending_energy",
           "area_rel_error", "volume_rel_error", "max_divergence", "max_divergence_gl", "dt",
           "sigma", "shape_rate", "n_grid", "tail", "wall")



@dataclass
class RunRecord:
    """Everything the output file holds (and a checkpoint needs to resume)."""

    delta: float
    bond: float
    initial: str
    t_end: float
    settings: EvolveSettings
    state: EvolveState
    history: dict
    snapshots: list = field(default_factory=list)
    snapshot_times: list = field(default_factory=list)
    next_snapshot: int = 0
    wall_seconds: float = 0.0
    max_div: float = 0.0
    area_drift: float = 0.0
    volume_drift: float = 0.0
    stationary: bool = False
    complete: bool = False


def snapshot(ev):
    """Shape and tension along the meridian: dict(time, s, r, z, tension, grid data)."""
    st = ev.state
    fr = ev.frame()
    B = fr.B
    prof = SpectralProfile(B, st.r, st.z, fr.gamma)
    s, r, z, g = prof.samples()
    return dict(time=st.t, s=s, r=r, z=z + st.z_offset, tension=g, grid_r=st.r.copy(),
                grid_z=st.z.copy(), grid_gamma=fr.gamma.copy(), z_offset=st.z_offset)


def default_snapshot_times(t_end):
    """11 evenly spaced times up to a finite t_end, else 0 and 1e-3 * 2^(k/2)."""
    if np.isfinite(t_end):
        return list(np.linspace(0.0, t_end, 11))
    return [0.0] + list(1e-3 * 2.0 ** np.arange(0, 24, 0.5))


def measurements(ev):
    """:func:`tether.analysis.measure.measure` quantities of the evolver's current state."""
    st = ev.state
    fr = ev.frame()
    prof = SpectralProfile(fr.B, st.r, st.z, fr.gamma)
    p = Profile(length=prof.length, r=prof.fun("r"), z=prof.fun("z"), psi=prof.fun("psi"),
                gamma=prof.fun("gamma"), c_m_rear=prof.c_m_rear())
    return measure(p)

