"""Settings, state and error of a time-dependent run."""
from dataclasses import dataclass

import numpy as np


class EvolveError(RuntimeError):
    """The time stepper cannot continue; the message says where and why."""



@dataclass
class EvolveSettings:
    N: int = 128                # initial grid size (nodes in theta on [0, pi])
    q: int = 8                  # grid intervals per Gauss-Legendre panel
    n: int = 16                 # Gauss-Legendre nodes per panel
    N_min: int = 64
    N_max: int = 640
    tail_max: float = 1e-8      # grow N when the spectral tail exceeds this
    tail_min: float = 1e-11     # shrink N when below (hysteresis)
    tol: float = 1e-6           # local error: normal displacement per step, in R0
    dt0: float = 1e-5
    dt_min: float = 1e-10
    dt_max: float = 1.0
    fixed_dt: float = 0.0       # > 0: constant steps, no error control (order studies)
    remesh: bool = True         # equidistribute after every accepted step
    adapt_N: bool = True
    ell: float = 0.3            # monitor: curvature length weight
    wphi: float = 0.2           # monitor: relative weight of c_phi
    smooth: float = 0.125       # monitor smoothing (fraction of N)
    stat_tol: float = 1e-6      # stationarity: co-moving velocity relative to max(|U|, 1)
    stat_rate: float = 1e-3     # stationarity: relative shape-change rate per unit time
    stat_steps: int = 3
    max_steps: int = 1000000
    max_wall: float = float("inf")
    gauge: str = "none"         # "mean": fix Int gamma dA = 0 (only for an exact sphere)
    pressure_gauge: str = "fit"  # the uniform normal traction removed from Df
    #                             (tether.evolve.frame.PRESSURE_GAUGES)
    validate_every: int = 10    # self-intersection check every so many steps
    filter_order: int = 36      # exponential filter on r, z after remeshing (0: none)
    scheme: str = "ros2"        # time integrator: "ros2" or "ros34pw2" (tether.evolve.scheme)
    deflate_every: int = -1     # > 0: change W on its positive real modes (eigenvalues
    #                             above deflate_min, as deflate says), recomputed every so
    #                             many steps and at every change of N
    #                             (Frame.positive_modes); 0: never; -1: the scheme's
    #                             default (ros2 0, ros34pw2 10)
    deflate_min: float = 10.0
    deflate: str = "stable"     # lam -> -|w . J v| ("stable"), -lam ("reflect"), or W = J
    #                             along the modes ("exact"); Evolver._deflation



@dataclass
class EvolveState:
    """Where a run stands: the grid shape (kept centred), time, step and counters."""

    r: np.ndarray
    z: np.ndarray
    t: float = 0.0
    dt: float = 1e-5
    z_offset: float = 0.0       # centroid position (the grid is kept centred)
    steps: int = 0
    rejected: int = 0
    stat_count: int = 0
    # the "fit" pressure gauge's weights in use and the step and grid size they were
    # computed at (Evolver._fit_weights): part of the state, so that a resumed run reuses
    # the same weights as the uninterrupted one and ends on the same bits
    fit_weights: np.ndarray = None
    fit_weights_step: int = 0
    fit_weights_grid: int = 0

    @property
    def N(self):
        return len(self.r)

