r"""Linear stability of a stationary state on the time stepper's discretisation.

The time stepper (:mod:`tether.evolve`) moves the grid values X = [r; z] of the Fourier
meridian (:mod:`tether.evolve.spectral`) with the grid velocity V(X) of the single layer,
the tension solved so that div_s V = 0 at the nodes.  A stationary state translates
rigidly: V(X*) = U* e_z.  In the frame moving with U* the perturbation dX obeys

    d(dX)/dt = J dX,   J = dV/dX at X*.

The exact Jacobian (V = S(X) Df(X, gamma), Div(X) V = 0 solved for gamma):

    J = P (Z + K) - S T A^-1 D_u,   P = I - S T A^-1 Div,   A = Div S T,

with Z = S dDf/dX (the force linearised at fixed tension, forward-mode exact: the W of the
time stepper is P Z), K = d(S(X) Df)/dX at fixed traction (the single layer's dependence on
the geometry; one-sided differences, one assembly per direction) and D_u = d(Div(X) u)/dX
at fixed u = V(X*) (analytic; it vanishes with the co-moving velocity).

**Shape and node motion.**  A displacement dX = eta tau along the surface moves the nodes
and not the shape.  At a stationary state the velocity on the surface is U* e_z
everywhere, so J (eta tau) = 0 up to the discretisation error: the N tangential
directions are (nearly) neutral node motion, and everything else is the dynamics of the
shape.  The shape dynamics are isolated by the normal-displacement problem: nodes moving
only along the fixed normals n* of X*, X = X* + zeta n*, have the exact evolution
zeta' = sigma(X) / (n* . n(X)), sigma = (V - U* e_z) . n, and its linearisation

    L = N^T J N + (dn/dX N)^T (u - U* e_z),     N = [diag(n_r); diag(n_z)]  (2N x N),

(the second term vanishes at a stationary state).  With ``gauge="remeshed"`` the normal
displacement is put on the grid as the time stepper's re-equidistribution puts it,
dX = D_R N zeta (D_R the remeshing's derivative), and L = N^T J D_R N + ...; in the
continuum both gauges give the same spectrum.  If J (eta tau) = 0 exactly, the
spectrum of J is that of L plus N zeros; :func:`full_spectrum` measures how far that
holds and the normal share of each eigenvector of J.

**Neutral modes and their removal.**  L has three neutral directions: the translation
zeta = n_z (centroid shift), and the tangents of the family of stationary states to a
change of volume and of area (the dynamics conserve both, so they cannot relax).  The
stepper keeps the centroid at z = 0, area and volume are fixed; so the physical
perturbations satisfy C zeta = 0 with the three functionals (quadrature on the grid)

    dV = Int zeta dA,   dA = -Int 2 H zeta dA,   dz_c = Int z zeta dA / V.

That subspace is invariant under Pi L, Pi = I - n_z c^T / (c^T n_z) the re-centring, and
the reduced operator Q^T Pi L Q (Q an orthonormal basis of the null space of C) carries
the shape spectrum with the neutral modes removed (deflation by projection).  The raw
L's eigenvalue nearest 0 whose eigenvector is closest to n_z is reported as the check
of the translation mode.

If every eigenvalue of the reduced operator has negative real part, the state is linearly
stable; the one with the largest real part, -1/tau, sets the relaxation time tau of the
final approach.
"""
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..steady.files import read_state
from . import mechanics, remesh, spectral
from .frame import DEFAULT_PRESSURE_GAUGE, Frame, gl_weights
from .mechanics import divergence_shape_derivative, normal_derivative
from .initial import initial_state
from .settings import EvolveSettings


class StabilityError(ValueError):
    """The linearisation cannot be built (bad input or an unusable state)."""


# ---------------------------------------------------------------------------- pieces
def normal_matrix(n_r, n_z):
    """N (2N, N): the normal displacement zeta -> dX = [n_r zeta; n_z zeta]."""
    return np.vstack([np.diag(n_r), np.diag(n_z)])


def tangent_matrix(t_r, t_z):
    return np.vstack([np.diag(t_r), np.diag(t_z)])


def constraint_functionals(B, r, z, terms):
    """C (3, N): first-order changes of volume, area and centroid height (the centroid
    at z = 0) under the normal displacement zeta, by the grid quadrature
    Int f dA = sum_j 2 pi r_j g_j w_j f_j."""
    w = 2.0 * np.pi * r * terms["g"] * B.w_odd
    vol = mechanics.meridian(B, r, z).volume()
    return np.vstack([w, -2.0 * terms["H"] * w, w * z / vol])


def null_space_basis(C, rtol=1e-9):
    """Orthonormal Q (N, N - rank C) with C Q = 0; rank by singular values > rtol s_max
    (on a sphere the volume and area functionals are parallel: rank 2)."""
    _, s, Vt = np.linalg.svd(C)
    rank = int(np.sum(s > rtol * s[0]))
    return Vt[rank:].T, rank


# ---------------------------------------------------------------------------- linearisation
@dataclass
class Linearisation:
    """The exact Jacobian of the time stepper's velocity about one shape."""

    B: object
    r: np.ndarray
    z: np.ndarray
    bond: float
    U: float                    # centroid velocity of the shape
    frame: object
    terms: dict
    W: np.ndarray = None        # frozen-kernel Jacobian P Z (2N, 2N)
    J: np.ndarray = None        # exact Jacobian (2N, 2N), if the full K was built
    JN: np.ndarray = None       # J N (2N, N)
    L: np.ndarray = None        # normal-displacement operator (N, N)
    comoving: float = 0.0       # max |u - U e_z| / |U|
    seconds: dict = field(default_factory=dict)
    gauge: str = "normal"

    @property
    def N(self):
        return self.B.N

    @property
    def X(self):
        return np.concatenate([self.r, self.z])


def _tension_solver(fr):
    if fr.gauge == "mean":
        N = fr.B.N
        lu = scipy.linalg.lu_factor(fr.tension_system())

        def solve(rhs):
            rhs = np.atleast_2d(rhs.T).T
            full = np.vstack([rhs, np.zeros((1, rhs.shape[1]))])
            return scipy.linalg.lu_solve(lu, full)[:N]
        return solve
    lu = scipy.linalg.lu_factor(fr.A)
    return lambda rhs: scipy.linalg.lu_solve(lu, rhs)


def remesh_map(B, settings=None):
    """R(X): the time stepper's re-equidistribution of the grid (no filter, fixed N),
    a tangential move of the nodes that keeps the shape."""
    s = settings or EvolveSettings()
    N = B.N

    def R(X):
        r, z = X[:N], X[N:]
        terms = mechanics.shape_terms(B, r, z, np.zeros(N), 0.0, 0.0)
        r2, z2 = remesh.equidistribute(B, r, z, terms, ell=s.ell, smooth=s.smooth, wphi=s.wphi)
        return np.concatenate([r2, z2])
    return R


def remesh_derivative(B, X, directions, settings=None, eps=1e-7):
    """D_R D: central differences of :func:`remesh_map` along the columns of D."""
    R = remesh_map(B, settings)
    out = np.empty((len(X), directions.shape[1]))
    for j in range(directions.shape[1]):
        d = directions[:, j]
        sc = eps / max(np.max(np.abs(d)), 1e-300)
        out[:, j] = (R(X + sc * d) - R(X - sc * d)) / (2.0 * sc)
    return out


GAUGES = ("normal", "remeshed")


def linearise(B, r, z, bond, full=False, gauge="normal", tension_gauge="none", eps=1e-7,
              pressure=DEFAULT_PRESSURE_GAUGE, zref=0.0, shift=0.0):
    """The Jacobian of the grid velocity V(X) about the shape (r, z) (module docstring).

    ``gauge``: how a normal displacement zeta of the shape is put on the grid: "normal"
    (nodes on the fixed normals, dX = N zeta) or "remeshed" (dX = D_R N zeta, the same
    shape on the grid that the time stepper's re-equidistribution gives it).
    ``full``: also the 2N x 2N exact Jacobian J (2N kernel-derivative columns instead of
    N).  ``tension_gauge="mean"`` fixes the mean tension (needed on an exact sphere,
    where a constant tension carries no velocity).  ``pressure``: the frame's pressure
    gauge (:data:`tether.evolve.frame.PRESSURE_GAUGES`); ``zref``, ``shift``: the
    hydrostatic reference height and a uniform normal traction put in Df before the gauge
    (:class:`tether.evolve.frame.Frame`; with a gauge other than "none" they change
    nothing)."""
    if gauge not in GAUGES:
        raise StabilityError(f"gauge must be one of {GAUGES}, got {gauge!r}")
    seconds = {}
    t0 = time.perf_counter()
    N = B.N
    fr = Frame(B, r, z, bond, zref, tension_gauge, pressure=pressure, shift=shift)
    d = fr.diagnostics()
    U = d["velocity"]
    terms = fr.terms0
    n_r, n_z = terms["n_r"], terms["n_z"]
    Nm = normal_matrix(n_r, n_z)
    X = np.concatenate([r, z])
    D = Nm if gauge == "normal" else remesh_derivative(B, X, Nm)
    Z, _ = fr.jacobian()
    solve = _tension_solver(fr)

    def project(M):
        return M - fr.SgT @ solve(fr.Div @ M)

    W = project(Z)
    Du = divergence_shape_derivative(B, r, z, fr.u)
    seconds["frozen"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if full:
        K = fr.kernel_derivative(eps=eps)
        J = W + project(K) - fr.SgT @ solve(Du)
        JD = J @ D
    else:
        KD = fr.kernel_derivative(D, eps=eps)
        J = None
        JD = W @ D + project(KD) - fr.SgT @ solve(Du @ D)
    seconds["kernel_derivative"] = time.perf_counter() - t0
    ucz = fr.u.copy()
    ucz[N:] -= U
    dnr, dnz = normal_derivative(B, r, z)
    L = Nm.T @ JD + (ucz[:N][:, None] * dnr + ucz[N:][:, None] * dnz) @ D
    comoving = float(np.max(np.abs(ucz)) / max(abs(U), 1e-300)) if bond > 0 else \
        float(np.max(np.abs(ucz)))
    return Linearisation(B=B, r=r, z=z, bond=bond, U=U, frame=fr, terms=terms, W=W, J=J,
                         JN=J @ Nm if J is not None else (JD if gauge == "normal" else None),
                         L=L, comoving=comoving, seconds=seconds, gauge=gauge)


# ---------------------------------------------------------------------------- spectra
def _normal_share(vec, terms, N):
    """|n . v| / |v| of each eigenvector column v = [v_r; v_z]: its normal content."""
    normal = vec[:N] * terms["n_r"][:, None] + vec[N:] * terms["n_z"][:, None]
    return np.linalg.norm(normal, axis=0) / np.linalg.norm(vec, axis=0)


def _sorted(lam, vec, count):
    order = np.argsort(-lam.real)[:count]
    return lam[order], vec[:, order]


def _reduce(lin, C):
    n_z = lin.terms["n_z"]
    c = C[2]
    Pi = np.eye(lin.N) - np.outer(n_z, c) / (c @ n_z)
    Q, _ = null_space_basis(C)
    PL = Pi @ lin.L
    return Q.T @ PL @ Q, Q, PL


def reduced_shape_operator(lin):
    """(R, Q): the shape dynamics with the neutral modes removed, R = Q^T Pi L Q, and the
    orthonormal basis Q (N, N - rank) of the physical normal displacements (module
    docstring).  A right eigenvector y of R is the displacement zeta = Q y; a left one,
    the functional zeta -> (Q y_l) . zeta that measures the mode's amplitude."""
    C = constraint_functionals(lin.B, lin.r, lin.z, lin.terms)
    reduced, Q, _ = _reduce(lin, C)
    return reduced, Q


def shape_spectrum(lin, count=8):
    """Leading eigenvalues of the shape dynamics with the neutral modes removed.

    Returns dict(eigenvalues (count,), eigenvectors (N, count) normal displacements,
    rank (number of constraints removed), neutral, translation):

    * ``eigenvalues``: of Q^T Pi L Q (module docstring), largest real part first;
    * ``neutral``: the ``rank`` eigenvalues of Pi L (re-centred, not restricted) whose
      eigenvectors have the largest share in the constraint directions -- the
      translation and the neighbouring stationary states of other area and volume; they
      should vanish -- with those shares (``neutral_content``) and the largest share
      among the other eigenvectors (``physical_content``, should be small);
    * ``translation``: on the raw L, the eigenvalue whose eigenvector is closest to n_z
      (|cos| of the angle: ``overlap``) and max |L n_z| / max |L| (``residual``)."""
    B, terms = lin.B, lin.terms
    L = lin.L
    n_z = terms["n_z"]
    C = constraint_functionals(B, lin.r, lin.z, terms)
    reduced, Q, PL = _reduce(lin, C)
    rank = B.N - Q.shape[1]
    lam, y = np.linalg.eig(reduced)
    lam, y = _sorted(lam, y, count)
    vec = Q @ y
    # the neutral modes of Pi L
    lam_p, v_p = np.linalg.eig(PL)
    Cn = C / np.linalg.norm(C, axis=1)[:, None]
    content = np.linalg.norm(Cn @ v_p, axis=0) / np.linalg.norm(v_p, axis=0)
    order = np.argsort(-content)
    neutral = order[:rank]
    # translation check on the raw operator
    lam_raw, v_raw = np.linalg.eig(L)
    nz = n_z / np.linalg.norm(n_z)
    overlap = np.abs(nz @ v_raw) / np.linalg.norm(v_raw, axis=0)
    near = np.argsort(np.abs(lam_raw))[:6]
    k = near[np.argmax(overlap[near])]
    translation = dict(eigenvalue=complex(lam_raw[k]), overlap=float(overlap[k]),
                       residual=float(np.max(np.abs(L @ n_z)) / np.max(np.abs(L))),
                       near_zero=[complex(x) for x in lam_raw[near]])
    return dict(eigenvalues=lam, eigenvectors=vec, rank=rank, translation=translation,
                neutral=[complex(x) for x in lam_p[neutral]],
                neutral_content=[float(x) for x in content[neutral]],
                physical_content=float(content[order[rank]]))


def full_spectrum(lin, count=8):
    """Leading eigenvalues of the exact 2N x 2N Jacobian J with the normal share of each
    eigenvector (|n . v| / |v| over the nodes), and the tangential-invariance defect
    max |J T| / max |J N| (0 if node motion along the surface were exactly neutral)."""
    if lin.J is None:
        raise StabilityError("the full Jacobian was not built (linearise(..., full=True))")
    t = lin.terms
    N = lin.N
    lam, vec = np.linalg.eig(lin.J)
    lam, vec = _sorted(lam, vec, count)
    share = _normal_share(vec, t, N)
    JT = lin.J @ tangent_matrix(t["t_r"], t["t_z"])
    return dict(eigenvalues=lam, normal_share=share,
                tangential_defect=float(np.max(np.abs(JT)) / np.max(np.abs(lin.JN))))


def frozen_spectrum(lin, count=8):
    """The same for W (the time stepper's frozen-kernel Jacobian) and for its normal
    problem N^T W N: which of W's eigenvalues are shape and which node motion."""
    t = lin.terms
    N = lin.N
    lam, vec = np.linalg.eig(lin.W)
    lam, vec = _sorted(lam, vec, count)
    share = _normal_share(vec, t, N)
    Nm = normal_matrix(t["n_r"], t["n_z"])
    lam_n = np.linalg.eigvals(Nm.T @ lin.W @ Nm)
    return dict(eigenvalues=lam, normal_share=share,
                normal_problem=lam_n[np.argsort(-lam_n.real)[:count]])


def mode_location(lin, v):
    """Where a normal-displacement eigenvector peaks: (node, r, z, arclength fraction)."""
    k = int(np.argmax(np.abs(v)))
    g = lin.terms["g"]
    s = np.cumsum(g) / np.sum(g)
    return dict(node=k, r=float(lin.r[k]), z=float(lin.z[k]), s=float(s[k]))


def state_on_grid(path, delta, N, settings=None, passes=40, tol=1e-12):
    """A stationary state from a ``tether steady`` file on the time stepper's grid of N
    nodes (:func:`tether.evolve.initial.initial_state`: equidistributed, centroid at z = 0), with
    the equidistribution iterated further (up to ``passes`` times, until the nodes move
    by less than ``tol``) so that the grid is a fixed point of the remeshing.  Returns
    (basis, r, z, last node move)."""
    s = settings or EvolveSettings()
    s = EvolveSettings(**{**s.__dict__, "N": N})
    st = initial_state(delta, str(path), s)
    B = spectral.basis(N, s.q, s.n)
    R = remesh_map(B, s)
    X = np.concatenate([st.r, st.z])
    move = np.inf
    for _ in range(passes):
        X2 = R(X)
        move = float(np.max(np.abs(X2 - X)))
        X = X2
        if move < tol:
            break
    r, z = X[:N], X[N:]
    mer = mechanics.meridian(B, r, z)
    zc = float(np.pi * np.sum(gl_weights(B) * mer.r.ravel() ** 2 * mer.z.ravel()
                              * mer.dz.ravel()) / mer.volume())
    return B, r, z - zc, move


def check_grid(N, q=8):
    if not (isinstance(N, (int, np.integer)) and N >= 32 and N % q == 0):
        raise StabilityError(f"grid size N = {N!r} must be an integer >= 32 and a "
                             f"multiple of {q}")


def stationary_stability(path, N, count=8, full=False, gauge="normal",
                         pressure=DEFAULT_PRESSURE_GAUGE):
    """Everything for one state file and grid size: dict with the shape spectrum (and
    the full/frozen spectra with ``full``), the state's residual on this grid, costs."""
    check_grid(N)
    t0 = time.perf_counter()
    st = read_state(path)
    delta, bond = float(st.delta), float(st.bond)
    B, r, z, move = state_on_grid(path, delta, N)
    lin = linearise(B, r, z, bond, full=full, gauge=gauge, pressure=pressure)
    sh = shape_spectrum(lin, count)
    out = dict(N=N, delta=delta, bo=bond, gauge=gauge, pressure=pressure, velocity=lin.U,
               comoving=lin.comoving, remesh_residual=move, shape=sh,
               seconds=dict(lin.seconds))
    t1 = time.perf_counter()
    if full:
        out["full"] = full_spectrum(lin, count)
        out["frozen"] = frozen_spectrum(lin, count)
    out["seconds"]["spectra"] = time.perf_counter() - t1
    out["seconds"]["total"] = time.perf_counter() - t0
    out["locations"] = [mode_location(lin, sh["eigenvectors"][:, k])
                        for k in range(sh["eigenvectors"].shape[1])]
    out["grid_r"], out["grid_z"] = r, z
    return out


def sphere_rates(eigenvalues, count, neutral=1e-6):
    """Decay rates -lambda of the first ``count`` shape modes of a sphere from its shape
    spectrum: on an exact sphere the volume and area functionals coincide, so one neutral
    mode (|lambda| < ``neutral``) stays in the spectrum; it is skipped."""
    lam = np.asarray(eigenvalues)
    lam = lam[np.abs(lam) > neutral]
    return -lam.real[:count]
