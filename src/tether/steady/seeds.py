"""Seeds of the stationary solver: the prolate spheroid with the vesicle's area and volume."""
import numpy as np
from scipy.optimize import brentq

from .. import scene
from . import shape_equation as se
from .collocation import Layout, Mesh


def prolate_axes(area, volume=scene.VOLUME):
    """Semi-axes (a, b), a >= b, of the prolate spheroid with this area and volume."""
    ab2 = 3.0 * volume / (4.0 * np.pi)

    def excess(a):
        b = np.sqrt(ab2 / a)
        e = np.sqrt(max(1.0 - b * b / (a * a), 0.0))
        if e < 1e-8:
            return 4.0 * np.pi * b * b - area
        return 2.0 * np.pi * b * b * (1.0 + a / (b * e) * np.arcsin(e)) - area

    a0 = ab2 ** (1.0 / 3.0)
    if excess(a0 * (1 + 1e-9)) >= 0:
        return a0, a0
    a = brentq(excess, a0 * (1 + 1e-9), 200.0 * a0, xtol=1e-15)
    return a, np.sqrt(ab2 / a)


def spheroid_profile(a, b, sigma):
    """State values of the spheroid (semi-axes a along z, b) at normalised arclength."""
    th = np.linspace(0.0, np.pi, 40001)
    rt, zt = b * np.cos(th), a * np.sin(th)
    speed = np.hypot(rt, zt)
    w = np.diff(th)
    s = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * w)])
    r, z = b * np.sin(th), a * (1.0 - np.cos(th))
    psi = np.arctan2(zt, rt)
    cm = a * b / (a * a * np.sin(th) ** 2 + b * b * np.cos(th) ** 2) ** 1.5
    cphi = np.where(r > 1e-12, np.sin(psi) / np.maximum(r, 1e-300), cm)
    Hm = -0.5 * (cm + cphi)
    Qv = r * np.gradient(Hm, s)
    da = 2 * np.pi * r * speed
    dv = np.pi * r * r * zt
    ar = np.concatenate([[0.0], np.cumsum(0.5 * (da[1:] + da[:-1]) * w)])
    vv = np.concatenate([[0.0], np.cumsum(0.5 * (dv[1:] + dv[:-1]) * w)])
    L = s[-1]
    out = np.zeros(np.shape(sigma) + (se.N_COMP,))
    for i, arr in enumerate((r, z, psi, Hm, Qv, np.zeros_like(r), ar, vv)):
        out[..., i] = np.interp(np.asarray(sigma) * L, s, arr)
    return out, L


def spheroid_guess(delta, settings):
    """Collocation state of the prolate spheroid with the vesicle's A and V."""
    mesh = Mesh(np.linspace(0.0, 1.0, settings.initial_panels + 1), settings.n)
    a, b = prolate_axes(scene.area(delta))
    ends, L = spheroid_profile(a, b, mesh.breaks)
    nodes, _ = spheroid_profile(a, b, mesh.nodes)
    lay = Layout(mesh, se.N_COMP, se.N_PARAM)
    X = lay.join(ends, nodes, np.array([L, 0.0, 0.0]))
    return mesh, X

