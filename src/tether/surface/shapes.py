"""Analytic test surfaces on graded panels: spheres and spheroids (lengths in R0 units).

``spheroid(axial, equatorial, n_uniform)`` parametrises the meridian by the polar angle
theta in [0, pi] (bottom pole first): r = b sin(theta), z = -a cos(theta).  For a slender
spheroid (a >> b) the traction varies on the tip scale theta ~ b/a, so the uniform panels
are complemented by panels whose size halves toward each pole down to theta ~ b/(2a).
"""
import numpy as np

from .meridian import Meridian, MeridianError

#: largest aspect ratio max(a, b) / min(a, b) of :func:`spheroid`: the graded panels reach
#: down to theta ~ (minor/major)/2, and beyond ~1e6 their ends near the tip no longer join
#: to the meridian's tolerance (measured: 1e6 builds, 1e8 fails)
MAX_ASPECT_RATIO = 1e6


def _check_positive(**kw):
    for name, v in kw.items():
        if not np.isfinite(v) or v <= 0:
            raise MeridianError(f"{name} must be a positive finite number, got {v!r}")


def graded_breaks(n_uniform, points, tip_scale):
    """Panel breaks on [0, pi]: ``n_uniform`` equal panels, refined geometrically (ratio 2)
    toward each of ``points`` until the panels touching a point are below ``tip_scale``."""
    if n_uniform < 2:
        raise ValueError(f"need at least 2 uniform panels, got {n_uniform}")
    h = np.pi / n_uniform
    breaks = set(np.linspace(0.0, np.pi, n_uniform + 1).tolist())
    for p in points:
        breaks.add(p)
        size = h
        while size > tip_scale:
            size *= 0.5
            for q in (p - size, p + size):
                if 0.0 < q < np.pi:
                    breaks.add(q)
    out = np.array(sorted(breaks))
    keep = np.concatenate([[True], np.diff(out) > 1e-14])
    return out[keep]


def spheroid(axial, equatorial, n_uniform=8, n=16, grade=True):
    """Meridian of the spheroid with semi-axes ``axial`` (along z) and ``equatorial``.

    With ``grade`` the panels are refined toward the points of highest curvature (the
    poles of a prolate spheroid, the rim of an oblate one) down to the scale
    theta ~ (minor/major)/2 on which the traction varies there.
    """
    _check_positive(axial=axial, equatorial=equatorial)
    a, b = float(axial), float(equatorial)
    if max(a, b) > MAX_ASPECT_RATIO * min(a, b):
        raise MeridianError(f"the aspect ratio max(axial, equatorial) / min(axial, "
                            f"equatorial) must be in [1, {MAX_ASPECT_RATIO:g}], got "
                            f"{max(a, b) / min(a, b):g}")

    def curve(t):
        return b * np.sin(t), -a * np.cos(t), b * np.cos(t), a * np.sin(t)

    if grade and a != b:
        points = (0.0, np.pi) if a > b else (0.5 * np.pi,)
        breaks = graded_breaks(n_uniform, points, 0.5 * min(b / a, a / b))
    else:
        breaks = np.linspace(0.0, np.pi, n_uniform + 1)
    return Meridian.from_parametrization(curve, breaks, n=n)


def sphere(radius=1.0, n_panels=4, n=16):
    """Meridian of a sphere on ``n_panels`` equal panels in the polar angle."""
    _check_positive(radius=radius)
    return spheroid(radius, radius, n_uniform=n_panels, n=n, grade=False)
