r"""Remeshing of the Fourier grid: resolution, equidistribution, filtering.

Tangential motion of the nodes changes no physics: after every accepted step the grid is
re-equidistributed in a curvature-weighted arclength (:func:`equidistribute`), the grid
size N grows (x 1.25) when the top quarter of the spectra of r, z or H exceeds
``tail_max`` relative and shrinks when it falls below ``tail_min``
(:func:`resolution_tail`), and an exponential filter (:func:`spectral_filter`) removes the
top modes that aliasing feeds.
"""
import numpy as np

from .mechanics import shape_terms
from .settings import EvolveError
from .spectral import basis, cos_coefficients, cos_primitive, cos_series, sin_coefficients, \
    synth_cos, synth_sin


def resolution_tail(B, r, z, H):
    """Relative size of the top quarter of the spectra of r, z and H (max of the three)."""
    N = B.N
    cut = int(0.75 * N)
    out = 0.0
    for c, scale in ((sin_coefficients(B, r), np.max(np.abs(r))),
                     (cos_coefficients(B, z), np.ptp(z)),
                     (cos_coefficients(B, H), max(np.max(np.abs(H)), 1.0))):
        out = max(out, float(np.max(np.abs(c[cut:])) / scale))
    return out


def spectral_filter(B, r, z, order=36, alpha=36.0):
    """Exponential filter exp(-alpha (k/N)^order) on the spectra of r and z.

    It removes the top ~10 % of the modes (factor 0.99 at k = 0.8 N, 0.4 at 0.9 N, 3e-3 at
    0.95 N) and leaves the resolved part of the spectrum alone: the standard cure for the
    slow growth of grid-scale modes fed by aliasing (products in the force, and the
    non-uniform resampling of the remeshing), which otherwise appears after ~1000 steps.
    """
    N = B.N
    fs = np.exp(-alpha * (B.k_sin / N) ** order)
    fc = np.exp(-alpha * (B.k_cos / N) ** order)
    return synth_sin(B, fs * (B.A_sin @ r)), synth_cos(B, fc * (B.A_cos @ z))


def monitor(B, terms, ell=0.3, smooth=0.125, wphi=0.2):
    r"""Mesh density per unit arclength, m = sqrt(1 + (ell c_m)^2 + (wphi ell c_phi)^2).

    The density combines the meridional curvature (necks, bulbs, poles) and, with a smaller
    weight, the circumferential curvature (a thin tether), then is smoothed in theta by a
    Gaussian filter exp(-(k / (smooth N))^2) on its cosine series (positive, even).
    Defaults chosen on the stationary state (Delta, Bo) = (0.93, 304): with N = 256 the
    velocity of its traction jump is a rigid translation to 1e-5 relative.
    """
    c_m, c_phi = terms["c_m"], terms["c_phi"]
    m = np.sqrt(1.0 + (ell * c_m) ** 2 + (wphi * ell * c_phi) ** 2)
    a = cos_coefficients(B, m)
    k = np.arange(B.N)
    a *= np.exp(-(k / (smooth * B.N)) ** 2)
    return a


def equidistribute(B, r, z, terms, N_new=None, ell=0.3, smooth=0.125, wphi=0.2):
    """New grid values (r, z) on N_new nodes equidistributing the monitor in theta.

    The new parameter beta has d(weighted arclength)/d beta uniform, weighted arclength
    density m(s) ds; the shape is the same curve (values of its interpolant), so this is
    pure reparametrisation: a tangential motion of the nodes.
    """
    N_new = B.N if N_new is None else N_new
    am = monitor(B, terms, ell=ell, smooth=smooth, wphi=wphi)
    mv = cos_series(am, B.theta)
    rho = mv * terms["g"]
    a = cos_coefficients(B, rho)
    a[np.arange(B.N) > 0.75 * B.N] = 0.0
    total = a[0] * np.pi
    target = total * (np.arange(N_new) + 0.5) / N_new
    # initial guess from a fine table, then Newton on Phi(theta) = target
    tf = np.linspace(0.0, np.pi, 8 * B.N + 1)
    Pf = cos_primitive(a, tf)
    if np.any(np.diff(Pf) <= 0):
        raise ValueError("monitor density is not positive: the shape is under-resolved")
    t = np.interp(target, Pf, tf)
    for _ in range(30):
        f = cos_primitive(a, t) - target
        d = cos_series(a, t)
        step = f / d
        t = np.clip(t - step, 0.0, np.pi)
        if np.max(np.abs(step)) < 1e-15:
            break
    r_new = B.eval_sin(t, 0) @ r
    z_new = B.eval_cos(t, 0) @ z
    return r_new, z_new


def remesh(B, r, z, settings, tail):
    """Re-equidistribute, and change N if the spectral tail asks for it."""
    N = B.N
    N_new = N
    if settings.adapt_N:
        if tail > settings.tail_max:
            N_new = int(np.ceil(1.25 * N / settings.q)) * settings.q
        elif tail < settings.tail_min and N > settings.N_min:
            N_new = max(settings.N_min, int(np.floor(0.8 * N / settings.q)) * settings.q)
    if N_new > settings.N_max:
        raise EvolveError(
            f"the shape needs more than N_max = {settings.N_max} grid nodes (spectral tail "
            f"{tail:.1e} > {settings.tail_max:g}): a neck or tether too thin to resolve")
    terms = shape_terms(B, r, z, np.zeros(N), 0.0, 0.0)
    r2, z2 = equidistribute(B, r, z, terms, N_new=N_new, ell=settings.ell,
                            smooth=settings.smooth, wphi=settings.wphi)
    if settings.filter_order:
        r2, z2 = spectral_filter(basis(N_new, settings.q, settings.n), r2, z2,
                                 order=settings.filter_order)
    return r2, z2

