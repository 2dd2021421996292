"""Initial shapes of a run: the prolate spheroid, the sphere, or a stored state."""
import h5py
import numpy as np

from .. import scene
from ..analysis.measure import profile_from_state
from ..steady.files import read_state
from ..steady.seeds import prolate_axes
from .files import FORMAT
from .frame import centroid
from .mechanics import meridian, shape_terms
from .profiles import grid_from_curve
from .remesh import equidistribute
from .settings import EvolveSettings, EvolveState
from .spectral import basis


def prolate_grid(delta, N, settings=None):
    """Grid values of the prolate spheroid with A = 4 pi + delta, V = 4 pi / 3."""
    a, b = prolate_axes(scene.area(delta))
    settings = settings or EvolveSettings()
    B = basis(N, settings.q, settings.n)
    th = B.theta
    return b * np.sin(th), -a * np.cos(th)



def initial_state(delta, initial, settings):
    """The :class:`EvolveState` to start from: ``initial`` is "prolate", "sphere", a path to
    an HDF5 file (steady or evolve) or (r, z) grid arrays; equidistributed and centred."""
    N = settings.N
    if isinstance(initial, tuple):
        r, z = (np.asarray(v, dtype=float) for v in initial)
    elif initial == "prolate":
        r, z = prolate_grid(delta, N, settings)
    elif initial == "sphere":
        B = basis(N, settings.q, settings.n)
        r, z = np.sin(B.theta), -np.cos(B.theta)
    else:
        r, z = shape_from_file(initial, N, settings)
    B = basis(len(r), settings.q, settings.n)
    if settings.remesh and initial != "sphere":
        for _ in range(3):
            terms = shape_terms(B, r, z, np.zeros(len(r)), 0.0, 0.0)
            r, z = equidistribute(B, r, z, terms, ell=settings.ell,
                                     smooth=settings.smooth, wphi=settings.wphi)
    zc = centroid(B, meridian(B, r, z))
    return EvolveState(r=r, z=z - zc, dt=settings.dt0, z_offset=zc)


def shape_from_file(path, N, settings):
    """Grid values from a tether steady file or a tether evolve file (its final state)."""
    with h5py.File(path, "r") as f:
        fmt = f.attrs.get("format")
        if fmt == FORMAT:
            g = f["state"]
            r, z = g["r"][()], g["z"][()]
            return r, z
    st = read_state(path)
    prof = profile_from_state(st)
    B = basis(N, settings.q, settings.n)
    return grid_from_curve(B, prof.r, prof.z, prof.length)

