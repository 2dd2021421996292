"""Helpers the test modules share (import them from here, not from conftest)."""
import numpy as np


def observed_order(h, err):
    """Least-squares slope of log(err) against log(h)."""
    h = np.asarray(h, dtype=float)
    err = np.asarray(err, dtype=float)
    return float(np.polyfit(np.log(h), np.log(err), 1)[0])


def dumbbell(neck=0.01, n_panels=48, n=16):
    """A smooth closed meridian of two bulbs joined by a thin tube (radius ~ ``neck``):
    z = -a cos(theta), r = a sin(theta) w(z), a = 1.5, with w = 1 on the lower bulb
    (z < 0.2), ``neck`` on the tube and 0.4 on the upper bulb (z > 1), joined by tanh
    steps of width 0.05.  Uniform panels in theta."""
    from tether.surface.meridian import Meridian

    a, width = 1.5, 0.05

    def w_and_dw(z):
        lo = 0.5 * (1 - np.tanh((z - 0.2) / width))
        hi = 0.5 * (1 + np.tanh((z - 1.0) / width))
        w = neck + (1 - neck) * lo + (0.4 - neck) * hi
        dlo = -0.5 / width / np.cosh((z - 0.2) / width) ** 2
        dhi = 0.5 / width / np.cosh((z - 1.0) / width) ** 2
        return w, (1 - neck) * dlo + (0.4 - neck) * dhi

    def curve(t):
        z, dz = -a * np.cos(t), a * np.sin(t)
        w, dw = w_and_dw(z)
        r = a * np.sin(t) * w
        dr = a * np.cos(t) * w + a * np.sin(t) * dw * dz
        return r, z, dr, dz

    return Meridian.from_parametrization(curve, np.linspace(0.0, np.pi, n_panels + 1), n=n)


def short_grid_run(path, t_end="0.004", extra=()):
    """Write a short grid run from the prolate spheroid at (0.93, 100), N = 64, to
    ``path`` (``tether evolve``; ``extra``: further options)."""
    from tether.cli.main import main as tether_main
    assert tether_main(["evolve", "--delta", "0.93", "--bo", "100", "--grid", "64",
                        "--t-end", t_end, "--quiet", "--threads", "1", *extra,
                        "--out", str(path)]) == 0
    return path
