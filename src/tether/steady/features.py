r"""Feature points of a stationary state in the normalised arclength sigma = s / L.

On a tethered shape the solution has internal layers where the tether joins the bulbs: H
changes from ~1 to ~1/(2 r) within a few tether radii.  As Bo grows the tether lengthens
and these layers move along sigma, so extrapolating states pointwise in sigma (the secant
predictor of :mod:`tether.steady.continuation`) puts the layers in the wrong place: for
the step (0.93, 800, 850 -> 950) its error in H is 97 % of H's scale (``state_scale``) and
in t_tau 10 % of max |t_tau|, against 67 % and 2.6 % when the layers are aligned first
(``studies/stall_diagnosis.py``).

:func:`feature_points` returns, for the panel polynomials of a state, the poles and the
points that locate the layers: the mother's equator (first maximum of r), the neck (the
narrowest minimum of r between the mother's and the daughter's equators), the daughter
junction (minimum of psi between the neck and the daughter's equator, the flare's
inflection) and the daughter's equator (last maximum of r).  Maxima and minima of r are
the up- and down-crossings of psi = pi/2 (r' = cos psi).  Shapes without a neck give the
poles and the mother's equator only.
"""
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from . import shape_equation as se

SAMPLES = 4000


def feature_points(state):
    """Sorted sigma of the poles and of the features present (module docstring)."""
    mesh, nodes = state.mesh, state.nodes

    def psi(sig):
        return mesh.interpolate(nodes[..., se.PSI], np.asarray(sig, dtype=float))

    def r(sig):
        return mesh.interpolate(nodes[..., se.R], np.asarray(sig, dtype=float))

    grid = np.unique(np.concatenate([np.linspace(0.0, 1.0, SAMPLES + 1), mesh.breaks]))
    values = psi(grid) - 0.5 * np.pi
    sign = np.sign(values)
    idx = np.nonzero(sign[:-1] * sign[1:] < 0)[0]
    ups, downs = [], []
    for i in idx:
        root = brentq(lambda x: psi(x) - 0.5 * np.pi, grid[i], grid[i + 1], xtol=1e-15)
        (ups if values[i + 1] > 0 else downs).append(root)
    points = [0.0, 1.0]
    if not ups:
        return np.array(points)
    mother = ups[0]
    points.append(mother)
    later = [u for u in ups if u > mother]
    necks = [d for d in downs if later and mother < d < later[-1]]
    if necks:
        daughter = later[-1]
        neck = necks[int(np.argmin(r(np.array(necks))))]
        inner = grid[(grid > neck) & (grid < daughter)]
        if len(inner) >= 3:
            i = int(np.argmin(psi(inner)))
            lo, hi = inner[max(i - 1, 0)], inner[min(i + 1, len(inner) - 1)]
            flare = float(minimize_scalar(psi, bounds=(lo, hi), method="bounded",
                                          options=dict(xatol=1e-14)).x)
            points += [neck, flare, daughter]
    return np.array(sorted(points))
