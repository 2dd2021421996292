r"""Time-dependent settling of an axisymmetric vesicle: the stepper of one vesicle.

Equations (dimensionless: R0, kappa, eta; time in eta R0^3 / kappa; docs/theory.md): the
membrane moves with the fluid, dx/dt = u(x) (plus any tangential motion of the nodes), with

    u = S[Df],   Df = -f_m(x, gamma) + Bo z n,   div_s u = 0 on S,

S the single layer of equal viscosities, f_m the Helfrich force with the tension gamma
(the Lagrange multiplier of local inextensibility).  Since Df is linear in gamma, the
constraint gives gamma by one linear solve: (Div S T) gamma = -Div S F(x), T the tension
operator and F the bending and gravity part.  This defines an ODE dx/dt = V(x), stiff
because bending makes dV/dx an operator of order 3 (explicit steps would need dt ~ h^3).

Representation: :mod:`tether.evolve.spectral` (a Fourier grid in a polar parameter, r odd
and z even; single layer through Gauss-Legendre panels of :mod:`tether.bie.single_layer`);
one shape and its operators: :class:`tether.evolve.frame.Frame`.

Time stepping: a Rosenbrock W-method (:mod:`tether.evolve.scheme`; ``settings.scheme``: ROS2,
second order, the default, or ROS34PW2, third order).  W is the exact
linearisation of the velocity about x_n through the force (bending, tension at fixed
gamma_n, gravity: forward-mode differentiation of the spectral formulas,
:mod:`tether.evolve.dual`) and the constraint, with the single-layer kernel frozen at x_n
(the only neglected part: S is a smoothing operator, not stiff).  A stage solve is the
saddle-point system (in the spirit of the semi-implicit schemes of Veerapaneni, Gueyffier,
Biros & Zorin, J. Comput. Phys. 228 (2009) 7233, where the tension is solved together with
the new positions)

    [ I - g h S J    -g h S T ] [k]   [v]
    [ Div S J         Div S T ] [mu] = [0],

so every stage velocity is divergence-free at x_n and the tension increment mu is solved
with it.  Step sizes come from the error estimate's component normal to the surface
(:mod:`tether.evolve.control`).

With ``deflate_every`` > 0 (ROS34PW2's default: 10) the stage matrix is that of W with its
real eigenvalues lam above ``deflate_min`` replaced by -|w . J v|, the exact Jacobian's
rate along each mode made a decay (``deflate = "stable"``, the default): on a thin tether
the frozen kernel gives W a spurious eigenvalue ~1e3 at the rear pole, which makes
I - gamma h W singular at h = 1 / (gamma lam) (docs/dynamics.md, "The stepper on the Fourier grid").

Remeshing (tangential motion of the nodes, which changes no physics;
:mod:`tether.evolve.remesh`): after every accepted step the grid is re-equidistributed in a
curvature-weighted arclength, and the grid size N adapts to the spectral tail.  The shape
is kept centred (volume centroid at z = 0); the centroid's position is integrated
separately.

Stationarity: two tests on ``stat_steps`` consecutive accepted steps (U the centroid
velocity, dz_c/dt = Int z u.n dA / V):

1. the velocity in the frame moving with the centroid is small against U,
   max_S |u - U e_z| <= ``stat_tol`` max(|U|, 1) (the full vector, not only its normal
   part sigma = (u - U e_z) . n: a tether can grow by tangential membrane flow while
   sigma hardly moves);
2. the shape changes slowly on its own length scales: the relative shape-change rate
   ``shape_rate`` = max_S |sigma| kappa_max <= ``stat_rate`` per unit time, kappa_max =
   max(|c_m|, |c_phi|) the larger principal curvature (1 / the local radius: the tether
   radius on a tether, the bulb radius on a bulb).  Test 1 alone is blind to thin
   tethers and small daughters: at (0.97, 490), t = 1, the co-moving velocity is
   ~2e-4 |U| while the daughter still deforms at 15-17 % per unit time (docs/dynamics.md).

Checks recorded at every step: area and volume relative errors against A = 4 pi + Delta,
V = 4 pi / 3 (raw: no correction is ever applied), max |div_s u| at the grid nodes,
bending energy.  A run that produces non-finite values, a self-intersecting or
axis-crossing meridian, a step below ``dt_min`` or a grid above ``N_max`` stops with
:class:`~tether.evolve.settings.EvolveError` and a diagnosis.
"""
import time
from dataclasses import dataclass, replace

import numpy as np

from .. import scene
from ..surface.meridian import MeridianError
from . import control
from .frame import PRESSURE_GAUGES, Frame, centroid
from .mechanics import meridian, shape_terms
from .record import HISTORY
from .remesh import remesh, resolution_tail
from .scheme import SCHEMES
from .settings import EvolveError, EvolveSettings
from .spectral import basis

# steps between recomputations of the "fit" pressure gauge's weights (Evolver._fit_weights)
FIT_WEIGHTS_EVERY = 10
# accepted steps on one grid after which the slow-growth guard judges (Evolver._watch_tail)
TREND_ARMED = 5
# what a failed stage raises: the trial is then retried with a smaller step
STAGE_FAILURES = (EvolveError, np.linalg.LinAlgError, MeridianError, ValueError)


@dataclass
class Trial:
    """Outcome of one trial step: the new grid values and the normalised error estimate
    (err <= 1 passes), or why it is rejected regardless of err (``failure``: the stage
    failed; ``guard``: the spectral-tail guard fired); ``tail``, the spectral tail of the
    new grid values, and ``remeshed``, the grid (r, z) the step hands on, when remeshed."""

    X: np.ndarray = None
    err: float = np.inf
    failure: str = ""
    guard: bool = False
    tail: float = np.nan
    remeshed: tuple = None

    @property
    def passes(self):
        return not self.failure and not self.guard and self.err <= 1.0


class Evolver:
    """Rosenbrock-W stepping of one vesicle; see the module docstring.

    ``jacobian_correction``: a matrix K (2N, 2N) added to the W-method's frozen-kernel
    Jacobian of every step (e.g. :func:`tether.evolve.mechanics.kernel_derivative`); only
    with a fixed grid size (``adapt_N = False``), since K belongs to one N.
    """

    def __init__(self, delta, bond, state, settings=None, progress=None, allow_sphere=False,
                 jacobian_correction=None):
        scene.check_case(delta, bond, allow_sphere)
        self.delta, self.bond = float(delta), float(bond)
        self.settings = settings or EvolveSettings()
        self.state = state
        self.area0 = scene.area(self.delta)
        self.progress = progress
        self.history = {k: [] for k in HISTORY}
        self.max_div = 0.0
        self.max_div_gl = 0.0
        self.area_drift = 0.0
        self.volume_drift = 0.0
        self._frame = None
        self.last_diag = None
        self.wall0 = time.perf_counter()
        self.cap = control.StepCap()
        self.guard_rejections = 0
        self.jacobian_correction = jacobian_correction
        if self.settings.deflate not in ("reflect", "exact", "stable"):
            raise ValueError(f"deflate must be 'reflect', 'exact' or 'stable', got "
                             f"{self.settings.deflate!r}")
        if self.settings.scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {sorted(SCHEMES)}, got "
                             f"{self.settings.scheme!r}")
        self.scheme = SCHEMES[self.settings.scheme]
        if self.settings.pressure_gauge not in PRESSURE_GAUGES:
            raise ValueError(f"pressure_gauge must be one of {PRESSURE_GAUGES}, got "
                             f"{self.settings.pressure_gauge!r}")
        self.exponent = -1.0 / self.scheme.estimate_order
        self._modes = None          # (steps, N, deflation) of the last positive_modes()
        self._tails = []            # (N, tail) of the last accepted steps (_watch_tail)
        self.trend_caps = 0

    def basis(self, N=None):
        s = self.settings
        return basis(self.state.N if N is None else N, s.q, s.n)

    def frame(self):
        """The :class:`Frame` of the current state (built, diagnosed and recorded in the
        history on first use after every step)."""
        if self._frame is None:
            st = self.state
            self._frame = Frame(self.basis(), st.r, st.z, self.bond, 0.0, self.settings.gauge,
                                jacobian_correction=self.jacobian_correction,
                                pressure=self.settings.pressure_gauge,
                                gauge_weights=self._fit_weights())
            if self._frame.pressure == "fit" and st.fit_weights is None:
                st.fit_weights = self._frame.gauge_weights
                st.fit_weights_step, st.fit_weights_grid = st.steps, st.N
            self._frame.deflation = self._deflation(self._frame)
            d = self._frame.diagnostics()
            self.last_diag = d
            self._record(d)
        return self._frame

    def _fit_weights(self):
        """The "fit" gauge's weights (Frame.fit_weights, a dense product of the size of the
        W-method's Jacobian) are computed anew every ``FIT_WEIGHTS_EVERY`` steps and at
        every change of N, and reused in between: any weights with sum 1 define a gauge
        (the velocity does not depend on it), and the best ones move slowly with the
        shape.  None: compute them in this frame."""
        st = self.state
        if (st.fit_weights is None or st.fit_weights_grid != st.N
                or st.steps - st.fit_weights_step >= FIT_WEIGHTS_EVERY):
            st.fit_weights = None
            return None
        return st.fit_weights

    def _watch_tail(self, N, tail, h):
        """The slow form of the stability guard: a spectral tail that has grown by more than
        ``control.TREND_GROWTH`` over the last ``trend_steps`` accepted steps at the same N
        (judged from ``TREND_ARMED`` of them on, so that it watches a grid soon after a
        refinement too) caps the steps (StepCap) before the grid adaptation mistakes the
        growth for under-resolution and refines without end."""
        if self._tails and self._tails[-1][0] != N:
            self._tails = []
        self._tails = (self._tails + [(N, tail)])[-self.scheme.trend_steps:]
        if control.trend_fires([t for _, t in self._tails],
                               min(TREND_ARMED, self.scheme.trend_steps),
                               self.settings.tail_max):
            self.trend_caps += 1
            self.cap.tighten(h)
            self._tails = []

    def _deflation(self, fr):
        """The stage matrix's correction on W's positive real modes (``deflate_every`` > 0):
        W' = W + U Wl^T with V, Wl the right and left eigenvectors of W's real eigenvalues
        lam above ``deflate_min`` and, as ``deflate`` says, U = V diag(-|mu| - lam) ("stable",
        the default: the eigenvalues become -|mu|, mu = w . J v the exact Jacobian's rate
        along the mode), U = -2 V diag(lam) ("reflect": they become -lam), both keeping W's
        range divergence-free, or U = (J - W) V ("exact": W made exact along V); recomputed
        every ``deflate_every`` steps and whenever N changes."""
        s, st = self.settings, self.state
        every = s.deflate_every if s.deflate_every >= 0 else self.scheme.deflate_every
        if every <= 0:
            return None
        m = self._modes
        if m is None or m[1] != st.N or st.steps - m[0] >= every:
            modes = fr.positive_modes(s.deflate_min)
            deflation = None
            if modes is not None:
                lam, V, Wl = modes
                if s.deflate == "reflect":
                    U = -2.0 * V * lam
                elif s.deflate == "exact":
                    U = fr.mode_correction(V)
                else:
                    # "stable": the exact Jacobian's rate along each mode, with the sign
                    # of a decay: lam -> -|w . J v|, in W's own (divergence-free) range
                    U = V * (-np.abs(fr.mode_rates(lam, V, Wl)) - lam)
                deflation = (U, Wl)
            self._modes = m = (st.steps, st.N, deflation)
        return m[2]

    def _record(self, d):
        st = self.state
        B = self.basis()
        tail = resolution_tail(B, st.r, st.z, self._frame.terms0["H"])
        a_err = d["area"] / self.area0 - 1.0
        v_err = d["volume"] / scene.VOLUME - 1.0
        self.area_drift = max(self.area_drift, abs(a_err))
        self.volume_drift = max(self.volume_drift, abs(v_err))
        self.max_div = max(self.max_div, d["divergence"])
        self.max_div_gl = max(self.max_div_gl, d["divergence_gl"])
        row = dict(time=st.t, velocity=d["velocity"], centroid=st.z_offset + d["zc"],
                   length=d["length"], min_radius=d["min_radius"],
                   bending_energy=d["bending_energy"], area_rel_error=a_err,
                   volume_rel_error=v_err, max_divergence=d["divergence"],
                   max_divergence_gl=d["divergence_gl"], dt=st.dt,
                   sigma=d["sigma"], shape_rate=d["shape_rate"], n_grid=st.N, tail=tail,
                   wall=time.perf_counter() - self.wall0)
        for k in HISTORY:
            self.history[k].append(row[k])
        d["tail"] = tail

    def stationary_now(self):
        d = self.last_diag
        # both tests (module docstring): the co-moving velocity against U, and the shape
        # change on the shape's own length scales, which the first misses on a thin tether
        s = self.settings
        return (d["rigid_residual"] <= s.stat_tol * max(abs(d["velocity"]), 1.0)
                and d["shape_rate"] <= s.stat_rate)

    @staticmethod
    def _tail(B, r, z):
        return resolution_tail(B, r, z, shape_terms(B, r, z, np.zeros(B.N), 0.0, 0.0)["H"])

    def trial(self, fr, X0, h, tail0):
        """One trial step of size h from the frame ``fr`` (grid values X0, spectral tail
        ``tail0`` of its H): a :class:`Trial`."""
        s = self.settings
        B = fr.B
        N = B.N
        c = self.scheme.gamma * h
        try:
            Xn, e = self.scheme.step(
                lambda v: fr.stage_solve(c, v),
                lambda X: Frame(B, X[:N], X[N:], self.bond, 0.0, s.gauge,
                                pressure=s.pressure_gauge,
                                gauge_weights=fr.gauge_weights).u, X0, h, fr.u)
            err = np.max(np.abs(e[:N] * fr.terms0["n_r"] + e[N:] * fr.terms0["n_z"])) / s.tol
            if not (np.all(np.isfinite(Xn)) and np.isfinite(err)):
                raise EvolveError("non-finite stage")
            if np.min(B.Vs @ Xn[:N]) <= 0:
                raise EvolveError("meridian crosses the axis")
            # stability guard (tether.evolve.control): the error estimate does not see
            # grid-scale modes that a too-long W step amplifies
            tail_n = resolution_tail(B, Xn[:N], Xn[N:], shape_terms(
                B, Xn[:N], Xn[N:], np.zeros(N), 0.0, 0.0)["H"])
            guard = s.fixed_dt <= 0 and control.guard_fires(tail_n, tail0, s.tail_max)
        except STAGE_FAILURES as exc:
            return Trial(failure=str(exc))
        tr = Trial(X=Xn, err=err, guard=guard, tail=tail_n)
        if s.remesh and s.fixed_dt <= 0 and tr.passes:
            # the guard also looks at the grid the step hands on: after a long step the
            # re-equidistribution can multiply the grid-scale content (measured: x 12 in
            # one step at h = 4e-2 on the Fig. 1 tether, where the step itself added
            # x 1.6), which the next step's guard would take as its starting point
            r2, z2 = remesh(B, Xn[:N], Xn[N:], s, tail_n)
            tr.remeshed = (r2, z2)
            if len(r2) == N and control.guard_fires(self._tail(B, r2, z2), tail0, s.tail_max):
                # ... unless remeshing the start itself does that (the first remeshing on a
                # new N: not the step's doing, and no shorter step would avoid it); the
                # start is remeshed on the trial's N, which its own tail might change
                r0, z0 = remesh(B, X0[:N], X0[N:], replace(s, adapt_N=False), tail0)
                tr.guard = control.guard_fires(self._tail(B, r2, z2),
                                               max(tail0, self._tail(B, r0, z0)), s.tail_max)
        return tr

    def step(self, t_limit=np.inf):
        """One accepted step (with retries); returns the step size taken."""
        s, st = self.settings, self.state
        fr = self.frame()
        h = s.fixed_dt if s.fixed_dt > 0 else min(st.dt, s.dt_max)
        h = min(h, t_limit - st.t) if np.isfinite(t_limit) else h
        tr, h, retried = self._accepted_trial(fr, h)
        st.t += h
        st.steps += 1
        if s.fixed_dt <= 0:
            st.dt = self._next_step_size(h, tr.err, retried)
        self._set_shape(*self._remeshed_shape(fr.B, tr, h))
        return h

    def _accepted_trial(self, fr, h):
        """Trial steps from the frame ``fr``, from size ``h`` down until one passes (a
        fixed step: the first, unless it fails): (trial, its size, whether one was
        rejected)."""
        s, st = self.settings, self.state
        X0 = np.concatenate([st.r, st.z])
        tail0 = resolution_tail(fr.B, st.r, st.z, fr.terms0["H"])
        retried = False
        while True:
            if h < s.dt_min and s.fixed_dt <= 0:
                raise EvolveError(
                    f"unstable or unresolved at t = {st.t:.6g}: the step size fell to "
                    f"{h:.2e} < dt_min = {s.dt_min:g} ({st.rejected} rejected steps so far)")
            tr = self.trial(fr, X0, h, tail0)
            if s.fixed_dt > 0:
                if tr.failure:
                    raise EvolveError(f"fixed step {h:g} failed at t = {st.t:.6g}: "
                                      f"{tr.failure}")
                return tr, h, retried
            if tr.passes:
                return tr, h, retried
            st.rejected += 1
            retried = True
            if tr.failure:
                h *= control.FAILURE_FACTOR
            elif tr.guard:
                self.guard_rejections += 1
                self.cap.tighten(h)
                h *= control.GUARD_FACTOR
            else:
                h *= control.retry_factor(tr.err, self.exponent)

    def _next_step_size(self, h, err, retried):
        """The controller's next step after an accepted step of size ``h`` and error
        ``err`` (tether.evolve.control), within the step cap."""
        dt = self.cap.apply(control.next_step(h, err, self.exponent))
        if self.scheme.hold_after_reject and retried:
            # no growth right after a rejection (Hairer & Wanner, Solving ODEs II,
            # IV.8): without it ROS34PW2 on the tether alternates accept/reject
            dt = min(dt, h)
        return dt

    def _remeshed_shape(self, B, tr, h):
        """(r, z) the accepted trial ``tr`` of size ``h`` on the grid ``B`` hands on:
        remeshed when the settings say so (the trend guard watching its tail)."""
        s = self.settings
        N = B.N
        r, z = tr.X[:N], tr.X[N:]
        if not s.remesh:
            return r, z
        if tr.remeshed is None:
            tr.tail = resolution_tail(B, r, z, shape_terms(B, r, z, np.zeros(N), 0,
                                                           0)["H"])
            tr.remeshed = remesh(B, r, z, s, tr.tail)
        if self.scheme.trend_steps and s.fixed_dt <= 0:
            self._watch_tail(N, tr.tail, h)
        return tr.remeshed

    def _set_shape(self, r, z):
        """Make (r, z), its centroid moved to z = 0, the state's shape; check it and its
        diagnostics, and count the steps it has been stationary."""
        s, st = self.settings, self.state
        Bn = self.basis(len(r))
        zc = centroid(Bn, meridian(Bn, r, z))
        st.r, st.z = r, z - zc
        st.z_offset += zc
        if s.validate_every and st.steps % s.validate_every == 0:
            try:
                meridian(Bn, st.r, st.z).validate()
            except MeridianError as exc:
                raise EvolveError(f"invalid shape at t = {st.t:.6g}: {exc}") from exc
        self._frame = None
        self.frame()
        d = self.last_diag
        if not np.isfinite(d["velocity"]) or not np.isfinite(d["bending_energy"]):
            raise EvolveError(f"non-finite diagnostics at t = {st.t:.6g}")
        st.stat_count = st.stat_count + 1 if self.stationary_now() else 0
