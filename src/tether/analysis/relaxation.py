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


def approach_to_rest(time, velocity, shape_rate, steady_velocity, samples=10):
    """E-folding times of |U / U_steady - 1| and of the shape-change rate over the second
    half of the run's time, and the history at ``samples`` times spread over the run."""
    t = np.asarray(time, dtype=float)
    u = np.asarray(velocity, dtype=float)
    rate = np.asarray(shape_rate, dtype=float)
    if steady_velocity == 0.0:
        raise ValueError("steady_velocity must be nonzero (the gap is relative to it)")
    gap = np.abs(u / steady_velocity - 1.0)
    late = t >= 0.5 * t[-1]
    pick = np.unique(np.searchsorted(t, np.linspace(t[0], t[-1], samples)).clip(0, len(t) - 1))
    return dict(fit_from=float(t[late][0]), fit_to=float(t[-1]),
                velocity_gap_efold=e_folding_time(t[late], gap[late]),
                shape_rate_efold=e_folding_time(t[late], rate[late]),
                history=[dict(time=float(t[i]), velocity=float(u[i]),
                              velocity_gap=float(gap[i]), shape_rate=float(rate[i]))
                         for i in pick])
