r"""Time-dependent settling of an axisymmetric vesicle (BRIEF.md sections 2-3, issue 4).

Equations (dimensionless: R0, kappa, eta; time in eta R0^3 / kappa): the membrane moves with
the fluid, dx/dt = u(x) (plus any tangential motion of the nodes), with

    u = S[Df],   Df = -f_m(x, gamma) + Bo z n,   div_s u = 0 on S,

S the single layer of equal viscosities, f_m the Helfrich force with the tension gamma
(the Lagrange multiplier of local inextensibility).  Since Df is linear in gamma, the
constraint gives gamma by one linear solve: (Div S T) gamma = -Div S F(x), T the tension
operator and F the bending and gravity part.  This defines an ODE dx/dt = V(x), stiff
because bending makes dV/dx an operator of order 3 (explicit steps would need dt ~ h^3).

Representation: :mod:`tether.evolve_spectral` (a Fourier grid in a polar parameter, r odd
and z even; single layer through Gauss-Legendre panels of :mod:`tether.single_layer`).

Time stepping: the two-stage Rosenbrock W-method ROS2 (Verwer, Spee, Blom & Hundsdorfer,
SIAM J. Sci. Comput. 20 (1999) 1456), second order for any approximation W of the
Jacobian, L-stable when W is exact:

    (I - g h W) k1 = V(x_n),   (I - g h W) k2 = V(x_n + h k1) - 2 k1,   g = 1 + 1/sqrt(2),
    x_{n+1} = x_n + h (3 k1 + k2) / 2,     error estimate e = h (k1 + k2) / 2
    (the difference to the embedded first-order solution x_n + h k1).

W is the exact linearisation of the velocity about x_n through the force (bending, tension
at fixed gamma_n, gravity: forward-mode differentiation of the spectral formulas) and the
constraint, with the single-layer kernel frozen at x_n (the only neglected part: S is a
smoothing operator, not stiff).  A stage solve is the saddle-point system (in the spirit of
the semi-implicit schemes of Veerapaneni, Gueyffier, Biros & Zorin, J. Comput. Phys. 228
(2009) 7233, where the tension is solved together with the new positions)

    [ I - g h S J    -g h S T ] [k]   [v]
    [ Div S J         Div S T ] [mu] = [0],

so every stage velocity is divergence-free at x_n and the tension increment mu is solved
with it.  Step sizes come from the error estimate: its component normal to the surface
(tangential errors are reparametrisation), max_j |e . n| <= tol (lengths in R0), with the
standard controller h <- h min(3, max(0.2, 0.9 (tol/err)^(1/2))).

Remeshing (tangential motion of the nodes, which changes no physics): after every accepted
step the grid is re-equidistributed in a curvature-weighted arclength
(:func:`tether.evolve_spectral.equidistribute`), and the grid size N grows (x 1.25) when
the top quarter of the spectra of r, z or H exceeds ``tail_max`` relative, and shrinks
when it falls below ``tail_min``.  The shape is kept centred (volume centroid at z = 0);
the centroid's position is integrated separately.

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
:class:`EvolveError` and a diagnosis.
"""
import json
import logging
import time
from dataclasses import asdict, dataclass, field

import numpy as np
import scipy.linalg

from . import spectral as es
from ..atomic import atomic_output
from ..surface.meridian import MeridianError
from ..bie.single_layer import single_layer_matrix

log = logging.getLogger("tether.evolve")

VOLUME = 4.0 * np.pi / 3.0
ROS_G = 1.0 + 1.0 / np.sqrt(2.0)
FORMAT = "tether-evolve-1"


class EvolveError(RuntimeError):
    """The time stepper cannot continue; the message says where and why."""


class _Reject(Exception):
    """Internal: reject the trial step (stability guard)."""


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
    validate_every: int = 10    # self-intersection check every so many steps
    filter_order: int = 36      # exponential filter on r, z after remeshing (0: none)


# ---------------------------------------------------------------------------- one geometry
class Frame:
    """Everything at one shape: single layer, tension solve, velocity and diagnostics."""

    def __init__(self, B, r, z, bond, zref, gauge="none"):
        self.B, self.r, self.z, self.bond, self.zref = B, r, z, bond, zref
        N = B.N
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(z))):
            raise EvolveError("non-finite node coordinates")
        self.terms0 = es.shape_terms(B, r, z, np.zeros(N), bond, zref)
        self.mer = es.meridian(B, r, z)
        self.S_gl = single_layer_matrix(self.mer)
        self.Sg = es.grid_single_layer(B, self.S_gl)
        self.T = es.tension_operator(B, self.terms0)
        self.Div = es.divergence_operator(B, r, self.terms0)
        self.SgT = self.Sg @ self.T
        self.A = self.Div @ self.SgT
        self.gauge = gauge
        self.w_area = 2.0 * np.pi * r * self.terms0["g"] * B.w_odd
        F = self.terms0["Df"]
        rhs = -self.Div @ (self.Sg @ F)
        self.gamma = self._solve_tension(rhs)
        self.Df = F + self.T @ self.gamma
        self.u = self.Sg @ self.Df
        if not np.all(np.isfinite(self.u)):
            raise EvolveError("non-finite velocity (tension solve failed)")
        self._lu = {}

    def _solve_tension(self, rhs):
        if self.gauge == "mean":
            N = self.B.N
            K = np.zeros((N + 1, N + 1))
            K[:N, :N] = self.A
            K[:N, N] = self.w_area
            K[N, :N] = self.w_area
            return np.linalg.solve(K, np.concatenate([rhs, [0.0]]))[:N]
        return np.linalg.solve(self.A, rhs)

    # -- diagnostics
    def diagnostics(self):
        B, mer = self.B, self.mer
        N, M = B.N, B.M
        t = self.terms0
        ur, uz = self.u[:N], self.u[N:]
        Dfgl = np.concatenate([B.Es0 @ self.Df[:N], B.Ec0 @ self.Df[N:]])
        ugl = self.S_gl @ Dfgl
        nr, nz = mer.normal
        w = (2.0 * np.pi * mer.r * mer.ds).ravel()
        un = ugl[:M] * nr.ravel() + ugl[M:] * nz.ravel()
        vol = mer.volume()
        U = float(np.sum(w * mer.z.ravel() * un) / vol)
        sigma_grid = np.abs(ur * t["n_r"] + (uz - U) * t["n_z"])
        sigma = float(np.max(sigma_grid))
        shape_rate = float(np.max(sigma_grid * np.maximum(np.abs(t["c_m"]),
                                                          np.abs(t["c_phi"]))))
        resid = float(max(np.max(np.abs(ur)), np.max(np.abs(uz - U))))
        div = float(np.max(np.abs(self.Div @ self.u)))
        # independent check between the grid nodes: div_s of the single-layer velocity at
        # the Gauss-Legendre nodes (per-panel spectral derivative, no grid interpolation)
        from ..bie.quadrature import differentiation_matrix
        D = differentiation_matrix(B.n)
        ur_gl, uz_gl = ugl[:M].reshape(mer.r.shape), ugl[M:].reshape(mer.r.shape)
        tr, tz = mer.tangent
        div_gl = (tr * (ur_gl @ D.T) + tz * (uz_gl @ D.T)) / mer.speed + ur_gl / mer.r
        div_gl = float(np.max(np.abs(div_gl)))
        H_gl = B.Ec0 @ self.terms0["H"]
        energy = float(2.0 * np.sum(H_gl ** 2 * w))
        return dict(velocity=U, sigma=sigma, shape_rate=shape_rate, rigid_residual=resid,
                    divergence=div,
                    divergence_gl=div_gl,
                    bending_energy=energy, area=mer.area(), volume=vol,
                    length=float(np.sum(mer.ds)), min_radius=_min_radius(mer),
                    zc=float(np.pi * np.sum(gl_w(B) * mer.r.ravel() ** 2 * mer.z.ravel()
                                            * mer.dz.ravel()) / vol))

    # -- W-method stage solves
    def jacobian(self):
        if not hasattr(self, "_J"):
            self._J = es.shape_terms(self.B, self.r, self.z, self.gamma, self.bond,
                                     self.zref, with_jacobian=True)["jacobian"]
            self._Z = self.Sg @ self._J
            self._DZ = self.Div @ self._Z
        return self._Z, self._DZ

    def stage_lu(self, c):
        if c not in self._lu:
            Z, DZ = self.jacobian()
            N = self.B.N
            extra = 1 if self.gauge == "mean" else 0
            K = np.zeros((3 * N + extra, 3 * N + extra))
            K[:2 * N, :2 * N] = np.eye(2 * N) - c * Z
            K[:2 * N, 2 * N:3 * N] = -c * self.SgT
            K[2 * N:3 * N, :2 * N] = DZ
            K[2 * N:3 * N, 2 * N:3 * N] = self.A
            if extra:
                K[2 * N:3 * N, 3 * N] = self.w_area
                K[3 * N, 2 * N:3 * N] = self.w_area
            scale = 1.0 / np.max(np.abs(K), axis=1)
            self._lu = {c: (scipy.linalg.lu_factor(K * scale[:, None], check_finite=False),
                            scale)}
        return self._lu[c]

    def stage_solve(self, c, v):
        lu, scale = self.stage_lu(c)
        N = self.B.N
        rhs = np.zeros(len(scale))
        rhs[:2 * N] = v
        return scipy.linalg.lu_solve(lu, rhs * scale, check_finite=False)[:2 * N]


def gl_w(B):
    from ..bie.quadrature import gauss_legendre
    return np.tile(gauss_legendre(B.n)[1], B.P)


def _min_radius(mer):
    """Smallest local minimum of r(s) away from the poles (the neck), else NaN."""
    r = mer.r.ravel()
    i = np.nonzero((r[1:-1] < r[:-2]) & (r[1:-1] <= r[2:]))[0] + 1
    return float(np.min(r[i])) if len(i) else float("nan")


# ---------------------------------------------------------------------------- state
@dataclass
class EvolveState:
    r: np.ndarray
    z: np.ndarray
    t: float = 0.0
    dt: float = 1e-5
    z_offset: float = 0.0       # centroid position (the grid is kept centred)
    steps: int = 0
    rejected: int = 0
    stat_count: int = 0

    @property
    def N(self):
        return len(self.r)


def prolate_grid(delta, N, settings=None):
    """Grid values of the prolate spheroid with A = 4 pi + delta, V = 4 pi / 3."""
    from ..steady.solve import prolate_axes
    a, b = prolate_axes(4.0 * np.pi + delta)
    settings = settings or EvolveSettings()
    B = es.basis(N, settings.q, settings.n)
    th = B.theta
    return b * np.sin(th), -a * np.cos(th)


def _check_inputs(delta, bond, allow_sphere=False):
    for name, v in (("delta", delta), ("bo", bond)):
        if not np.isfinite(v):
            raise ValueError(f"{name} must be a finite number, got {v!r}")
    if delta < 0 or (delta == 0 and not allow_sphere):
        raise ValueError(f"delta (excess area) must be > 0, got {delta} (Delta = 0 is a "
                         "sphere, which cannot deform)")
    if bond < 0:
        raise ValueError(f"bo (Bond number) must be >= 0, got {bond}")


def _remesh(B, r, z, settings, tail):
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
    terms = es.shape_terms(B, r, z, np.zeros(N), 0.0, 0.0)
    r2, z2 = es.equidistribute(B, r, z, terms, N_new=N_new, ell=settings.ell,
                               smooth=settings.smooth, wphi=settings.wphi)
    if settings.filter_order:
        r2, z2 = es.spectral_filter(es.basis(N_new, settings.q, settings.n), r2, z2,
                                    order=settings.filter_order)
    return r2, z2


# ---------------------------------------------------------------------------- stepping
class Evolver:
    """ROS2 stepping of one vesicle; see the module docstring."""

    def __init__(self, delta, bond, state, settings=None, progress=None, allow_sphere=False):
        _check_inputs(delta, bond, allow_sphere)
        self.delta, self.bond = float(delta), float(bond)
        self.settings = settings or EvolveSettings()
        self.state = state
        self.area0 = 4.0 * np.pi + self.delta
        self.progress = progress
        self.history = {k: [] for k in HISTORY}
        self.max_div = 0.0
        self.area_drift = 0.0
        self.volume_drift = 0.0
        self.frame = None
        self.last_diag = None
        self.wall0 = time.perf_counter()
        self.dt_cap = np.inf
        self.guard_rejections = 0

    def basis(self, N=None):
        s = self.settings
        return es.basis(self.state.N if N is None else N, s.q, s.n)

    def _frame(self):
        if self.frame is None:
            st = self.state
            self.frame = Frame(self.basis(), st.r, st.z, self.bond, 0.0, self.settings.gauge)
            d = self.frame.diagnostics()
            self.last_diag = d
            self._record(d)
        return self.frame

    def _record(self, d):
        st = self.state
        B = self.basis()
        tail = es.resolution_tail(B, st.r, st.z, self.frame.terms0["H"])
        a_err = d["area"] / self.area0 - 1.0
        v_err = d["volume"] / VOLUME - 1.0
        self.area_drift = max(self.area_drift, abs(a_err))
        self.volume_drift = max(self.volume_drift, abs(v_err))
        self.max_div = max(self.max_div, d["divergence"])
        self.max_div_gl = max(getattr(self, "max_div_gl", 0.0), d["divergence_gl"])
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

    def step(self, t_limit=np.inf):
        """One accepted step (with retries); returns the step size taken."""
        s, st = self.settings, self.state
        fr = self._frame()
        B = fr.B
        N = B.N
        h = s.fixed_dt if s.fixed_dt > 0 else min(st.dt, s.dt_max)
        h = min(h, t_limit - st.t) if np.isfinite(t_limit) else h
        X0 = np.concatenate([st.r, st.z])
        n_r, n_z = fr.terms0["n_r"], fr.terms0["n_z"]
        fr_tail = es.resolution_tail(B, st.r, st.z, fr.terms0["H"])
        while True:
            if h < s.dt_min and s.fixed_dt <= 0:
                raise EvolveError(
                    f"unstable or unresolved at t = {st.t:.6g}: the step size fell to "
                    f"{h:.2e} < dt_min = {s.dt_min:g} ({st.rejected} rejected steps so far)")
            c = ROS_G * h
            ok = True
            try:
                k1 = fr.stage_solve(c, fr.u)
                X1 = X0 + h * k1
                fr1 = Frame(B, X1[:N], X1[N:], self.bond, 0.0, s.gauge)
                k2 = fr.stage_solve(c, fr1.u - 2.0 * k1)
                Xn = X0 + 0.5 * h * (3.0 * k1 + k2)
                e = 0.5 * h * (k1 + k2)
                err = np.max(np.abs(e[:N] * n_r + e[N:] * n_z)) / s.tol
                if not (np.all(np.isfinite(Xn)) and np.isfinite(err)):
                    raise EvolveError("non-finite stage")
                rho = B.Vs @ Xn[:N]
                if np.min(rho) <= 0:
                    raise EvolveError("meridian crosses the axis")
                # stability guard: the error estimate does not see grid-scale modes that a
                # too-long W step amplifies; reject a step that multiplies the spectral
                # tail of H by more than 3 (once it is above 1e-3 tail_max)
                tail_n = es.resolution_tail(B, Xn[:N], Xn[N:], es.shape_terms(
                    B, Xn[:N], Xn[N:], np.zeros(N), 0.0, 0.0)["H"])
                if tail_n > max(3.0 * fr_tail, 1e-3 * s.tail_max) and s.fixed_dt <= 0:
                    ok, err, reason = True, 4.0, "tail growth"
                    self.guard_rejections += 1
                    self.dt_cap = 0.7 * h      # relaxed by 2 % per accepted step
                    raise _Reject()
            except _Reject:
                pass
            except (EvolveError, np.linalg.LinAlgError, MeridianError, ValueError) as exc:
                ok = False
                err = np.inf
                reason = str(exc)
            if s.fixed_dt > 0:
                if not ok:
                    raise EvolveError(f"fixed step {h:g} failed at t = {st.t:.6g}: {reason}")
                break
            if ok and err <= 1.0:
                break
            st.rejected += 1
            fac = 0.25 if not ok else max(0.2, 0.9 * err ** -0.5)
            h *= fac
        # accept
        st.t += h
        st.steps += 1
        if s.fixed_dt <= 0:
            st.dt = h * min(3.0, max(0.2, 0.9 * max(err, 1e-10) ** -0.5))
            if np.isfinite(self.dt_cap):
                st.dt = min(st.dt, self.dt_cap)
                self.dt_cap *= 1.02
        r, z = Xn[:N], Xn[N:]
        if s.remesh:
            tail = es.resolution_tail(B, r, z, es.shape_terms(B, r, z, np.zeros(N), 0, 0)["H"])
            r, z = _remesh(B, r, z, s, tail)
        # keep the centroid at z = 0
        Bn = self.basis(len(r))
        mer = es.meridian(Bn, r, z)
        zc = float(np.pi * np.sum(gl_w(Bn) * mer.r.ravel() ** 2 * mer.z.ravel()
                                  * mer.dz.ravel()) / mer.volume())
        st.r, st.z = r, z - zc
        st.z_offset += zc
        if s.validate_every and st.steps % s.validate_every == 0:
            try:
                es.meridian(Bn, st.r, st.z).validate()
            except MeridianError as exc:
                raise EvolveError(f"invalid shape at t = {st.t:.6g}: {exc}") from exc
        self.frame = None
        self._frame()
        d = self.last_diag
        if not np.isfinite(d["velocity"]) or not np.isfinite(d["bending_energy"]):
            raise EvolveError(f"non-finite diagnostics at t = {st.t:.6g}")
        st.stat_count = st.stat_count + 1 if self.stationary_now() else 0
        return h


HISTORY = ("time", "velocity", "centroid", "length", "min_radius", "bending_energy",
           "area_rel_error", "volume_rel_error", "max_divergence", "max_divergence_gl", "dt",
           "sigma", "shape_rate", "n_grid", "tail", "wall")


# ---------------------------------------------------------------------------- driver
@dataclass
class RunRecord:
    """Everything the output file holds (and a checkpoint needs to resume)."""

    delta: float
    bond: float
    initial: str
    t_end: float
    settings: EvolveSettings
    state: EvolveState
    history: dict
    snapshots: list = field(default_factory=list)
    snapshot_times: list = field(default_factory=list)
    next_snapshot: int = 0
    wall_seconds: float = 0.0
    max_div: float = 0.0
    area_drift: float = 0.0
    volume_drift: float = 0.0
    stationary: bool = False
    complete: bool = False


def snapshot(ev, B=None):
    """Shape and tension along the meridian: dict(time, s, r, z, tension, grid data)."""
    st = ev.state
    fr = ev._frame()
    B = fr.B
    prof = es.SpectralProfile(B, st.r, st.z, fr.gamma)
    s, r, z, g = prof.samples()
    return dict(time=st.t, s=s, r=r, z=z + st.z_offset, tension=g, grid_r=st.r.copy(),
                grid_z=st.z.copy(), grid_gamma=fr.gamma.copy(), z_offset=st.z_offset)


def default_snapshot_times(t_end):
    if np.isfinite(t_end):
        return list(np.linspace(0.0, t_end, 11))
    return [0.0] + list(1e-3 * 2.0 ** np.arange(0, 24, 0.5))


def measurements(ev):
    """tether.measure quantities of the current state."""
    from ..analysis.measure import Profile, measure
    st = ev.state
    fr = ev._frame()
    prof = es.SpectralProfile(fr.B, st.r, st.z, fr.gamma)
    p = Profile(length=prof.length, r=prof.fun("r"), z=prof.fun("z"), psi=prof.fun("psi"),
                gamma=prof.fun("gamma"), c_m_rear=prof.c_m_rear())
    return measure(p)


def run(record, progress=None, checkpoint=None, checkpoint_seconds=60.0):
    """Advance ``record`` to t_end (or stationarity); returns the evolver at the end."""
    s = record.settings
    ev = Evolver(record.delta, record.bond, record.state, s, progress,
                 allow_sphere=s.gauge == "mean")
    ev.history = record.history if record.history["time"] else ev.history
    ev.max_div, ev.area_drift, ev.volume_drift = (record.max_div, record.area_drift,
                                                  record.volume_drift)
    resumed = bool(record.history["time"])
    if resumed:
        # the current state's diagnostics are already the last history row
        hist = {k: list(v) for k, v in record.history.items()}
        ev._frame()
        ev.history = hist
    else:
        ev._frame()
    record.history = ev.history
    t0 = time.perf_counter() - record.wall_seconds
    ev.wall0 = t0
    last_ck = time.perf_counter()
    last_print = 0.0
    times = record.snapshot_times
    st = ev.state

    def take_snapshots():
        while record.next_snapshot < len(times) and st.t >= times[record.next_snapshot] - 1e-12:
            record.snapshots.append(snapshot(ev))
            record.next_snapshot += 1

    take_snapshots()
    t_end = record.t_end
    while True:
        if np.isfinite(t_end) and st.t >= t_end * (1 - 1e-12):
            break
        if not np.isfinite(t_end) and st.stat_count >= s.stat_steps:
            record.stationary = True
            break
        if st.steps >= s.max_steps or time.perf_counter() - t0 > s.max_wall:
            break
        # land on snapshot times
        lim = t_end
        if record.next_snapshot < len(times):
            lim = min(lim, times[record.next_snapshot])
        ev.step(lim)
        take_snapshots()
        record.wall_seconds = time.perf_counter() - t0
        record.max_div, record.area_drift, record.volume_drift = (ev.max_div, ev.area_drift,
                                                                  ev.volume_drift)
        now = time.perf_counter()
        if progress and (now - last_print > 2.0 or st.steps < 3):
            d = ev.last_diag
            progress(f"t = {st.t:.6g}  dt = {st.dt:.3e}  U = {d['velocity']:.8g}  "
                     f"area drift {ev.history['area_rel_error'][-1]:+.2e}  sigma/|U| "
                     f"{d['sigma'] / max(abs(d['velocity']), 1.0):.2e}  shape rate "
                     f"{d['shape_rate']:.1e}/t  N = {st.N}  "
                     f"steps {st.steps} (+{st.rejected} rejected)  {record.wall_seconds:.0f} s")
            last_print = now
        if checkpoint and now - last_ck > checkpoint_seconds:
            checkpoint(record, ev)
            last_ck = now
    record.stationary = bool(st.stat_count >= s.stat_steps)
    record.wall_seconds = time.perf_counter() - t0
    # complete: t_end reached, or (without t_end) stationary; a cap leaves it incomplete
    record.complete = bool(st.t >= t_end * (1 - 1e-12)) if np.isfinite(t_end) \
        else record.stationary
    if not record.snapshots or record.snapshots[-1]["time"] != st.t:
        record.snapshots.append(snapshot(ev))
    return ev


def evolve(delta, bond, initial="prolate", t_end=np.inf, settings=None, progress=None,
           snapshot_times=None, allow_sphere=False):
    """Run from an initial shape; returns (record, evolver).  ``initial``: "prolate",
    "sphere" (with settings.gauge = "mean"), a path to an HDF5 file, or (r, z) grid arrays."""
    settings = settings or EvolveSettings()
    _check_inputs(delta, bond, allow_sphere or settings.gauge == "mean")
    state = initial_state(delta, initial, settings)
    t_end = float(t_end) if t_end is not None else np.inf
    rec = RunRecord(delta=float(delta), bond=float(bond),
                    initial=initial if isinstance(initial, str) else "arrays",
                    t_end=t_end, settings=settings, state=state,
                    history={k: [] for k in HISTORY},
                    snapshot_times=list(snapshot_times) if snapshot_times is not None
                    else default_snapshot_times(t_end))
    ev = run(rec, progress=progress)
    return rec, ev


def initial_state(delta, initial, settings):
    N = settings.N
    if isinstance(initial, tuple):
        r, z = (np.asarray(v, dtype=float) for v in initial)
    elif initial == "prolate":
        r, z = prolate_grid(delta, N, settings)
    elif initial == "sphere":
        B = es.basis(N, settings.q, settings.n)
        r, z = np.sin(B.theta), -np.cos(B.theta)
    else:
        r, z = shape_from_file(initial, N, settings)
    B = es.basis(len(r), settings.q, settings.n)
    if settings.remesh and initial != "sphere":
        for _ in range(3):
            terms = es.shape_terms(B, r, z, np.zeros(len(r)), 0.0, 0.0)
            r, z = es.equidistribute(B, r, z, terms, ell=settings.ell,
                                     smooth=settings.smooth, wphi=settings.wphi)
    mer = es.meridian(B, r, z)
    zc = float(np.pi * np.sum(gl_w(B) * mer.r.ravel() ** 2 * mer.z.ravel()
                              * mer.dz.ravel()) / mer.volume())
    return EvolveState(r=r, z=z - zc, dt=settings.dt0, z_offset=zc)


def shape_from_file(path, N, settings):
    """Grid values from a tether steady file or a tether evolve file (its final state)."""
    import h5py
    with h5py.File(path, "r") as f:
        fmt = f.attrs.get("format")
        if fmt == FORMAT:
            g = f["state"]
            r, z = g["r"][()], g["z"][()]
            return r, z
    from ..steady.files import read_state
    from ..analysis.measure import profile_from_state
    st = read_state(path)
    prof = profile_from_state(st)
    B = es.basis(N, settings.q, settings.n)
    return es.grid_from_curve(B, prof.r, prof.z, prof.length)


# ---------------------------------------------------------------------------- files
def write_record(path, record, ev=None, final=True, extra=None):
    """Write the run atomically (:func:`tether.atomic.atomic_output`)."""
    import h5py
    from ..version import code_version

    st = record.state
    attrs = dict(format=FORMAT, delta=record.delta, bo=record.bond, initial=record.initial,
                 t_end=record.t_end, complete=bool(record.complete and final),
                 checkpoint=not final,
                 settings=json.dumps(asdict(record.settings)), version=code_version(),
                 wall_seconds=record.wall_seconds, final_time=st.t,
                 stationary=bool(record.stationary), area_drift=record.area_drift,
                 volume_drift=record.volume_drift, max_surface_divergence=record.max_div,
                 max_surface_divergence_gl=float(max(record.history.get(
                     "max_divergence_gl", [0.0]) or [0.0])),
                 steps=st.steps, rejected_steps=st.rejected, n_grid=st.N)
    if ev is not None and final:
        d = ev.last_diag
        m = measurements(ev)
        U = d["velocity"]
        attrs.update(velocity=U, area_rel_error=abs(d["area"] / ev.area0 - 1.0),
                     volume_rel_error=abs(d["volume"] / VOLUME - 1.0),
                     residual=d["rigid_residual"] / max(abs(U), 1e-300) if record.bond > 0
                     else d["rigid_residual"],
                     sigma=d["sigma"], shape_rate=d["shape_rate"],
                     n_nodes=int(ev._frame().B.M),
                     bending_energy=d["bending_energy"], meridian_length=d["length"],
                     centroid=st.z_offset + d["zc"])
        for k, v in m.items():
            attrs[k] = v
    if extra:
        attrs.update(extra)
    with atomic_output(path) as tmp, h5py.File(tmp, "w") as f:
        for k, v in attrs.items():
            f.attrs[k] = v
        h = f.create_group("history")
        for k, v in record.history.items():
            h.create_dataset(k, data=np.asarray(v, dtype=float))
        sg = f.create_group("snapshots")
        sg.attrs["times"] = np.asarray(record.snapshot_times, dtype=float)
        sg.attrs["next"] = record.next_snapshot
        for i, snap in enumerate(record.snapshots):
            g = sg.create_group(f"{i:04d}")
            g.attrs["time"] = snap["time"]
            g.attrs["z_offset"] = snap["z_offset"]
            for k in ("s", "r", "z", "tension", "grid_r", "grid_z", "grid_gamma"):
                g.create_dataset(k, data=snap[k])
        g = f.create_group("state")
        for k in ("r", "z"):
            g.create_dataset(k, data=getattr(st, k))
        for k in ("t", "dt", "z_offset", "steps", "rejected", "stat_count"):
            g.attrs[k] = getattr(st, k)


def read_record(path):
    """A :class:`RunRecord` from an evolve file (final or checkpoint)."""
    import h5py
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT:
            raise ValueError(f"{path} is not a tether evolve file")
        a = f.attrs
        settings = EvolveSettings(**json.loads(a["settings"]))
        g = f["state"]
        st = EvolveState(r=g["r"][()], z=g["z"][()], t=float(g.attrs["t"]),
                         dt=float(g.attrs["dt"]), z_offset=float(g.attrs["z_offset"]),
                         steps=int(g.attrs["steps"]), rejected=int(g.attrs["rejected"]),
                         stat_count=int(g.attrs["stat_count"]))
        n_rows = len(f["history"]["time"])
        hist = {k: list(f["history"][k][()]) if k in f["history"] else [np.nan] * n_rows
                for k in HISTORY}
        sg = f["snapshots"]
        snaps = []
        for name in sorted(sg):
            gg = sg[name]
            d = {k: gg[k][()] for k in gg}
            d["time"] = float(gg.attrs["time"])
            d["z_offset"] = float(gg.attrs["z_offset"])
            snaps.append(d)
        rec = RunRecord(delta=float(a["delta"]), bond=float(a["bo"]),
                        initial=str(a["initial"]), t_end=float(a["t_end"]),
                        settings=settings, state=st, history=hist, snapshots=snaps,
                        snapshot_times=list(sg.attrs["times"]),
                        next_snapshot=int(sg.attrs["next"]),
                        wall_seconds=float(a["wall_seconds"]),
                        max_div=float(a["max_surface_divergence"]),
                        area_drift=float(a["area_drift"]),
                        volume_drift=float(a["volume_drift"]),
                        stationary=bool(a["stationary"]), complete=bool(a["complete"]))
    return rec
