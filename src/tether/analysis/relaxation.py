"""How fast a time-dependent run approaches rest: e-folding times of decaying series.

Used on the histories of `tether evolve` runs (docs/dynamics.md): the gap between the
settling velocity and the stationary one, |U / U_steady - 1|, and the shape-change rate
both decay as exp(-t / tau) on the final, linear approach; tau is then -1 / lambda of the
slowest decaying mode of the linearised evolution (docs/stability.md).
"""
import numpy as np


def e_folding_time(t, y):
    """tau of y ~ exp(-t / tau): -1 / slope of a least-squares fit of log y against t
    (inf for a flat y, negative for a growing one).  ``y`` must be positive."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if t.shape != y.shape or t.size < 2:
        raise ValueError(f"t and y must be 1-D of the same length >= 2, got {t.shape} "
                         f"and {y.shape}")
    if not np.all(y > 0.0):
        raise ValueError(f"y must be > 0 for a log-linear fit; its smallest value is "
                         f"{np.min(y):g}")
    slope = np.polyfit(t, np.log(y), 1)[0]
    return float(-1.0 / slope) if slope != 0.0 else float("inf")
