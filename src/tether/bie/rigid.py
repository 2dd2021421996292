r"""Resistance problem: traction on a rigid axisymmetric body translating along its axis.

Solves, for the shape S and unit velocity e_z (eta = 1),

    -(1/(8 pi)) Int_S G . t dS = e_z  on S,      Int_S t . n dS = 0.

The single layer annihilates the normal field (Int_S G . n dS = 0 on a closed surface),
so the traction is defined only up to c n.  The null space is removed explicitly by the
rank-one deflation (Wielandt)

    (S + alpha n (W n)^T) t = e_z,        alpha = (2/3) R_A / A,  R_A = sqrt(A / 4 pi),

whose solution satisfies (W n)^T t = 0 exactly because (W n)^T S = 0 and
(W n)^T e_z = Int n_z dS = 0 (W: the quadrature weights 2 pi r ds).  alpha gives the
normal mode the eigenvalue 2 R_A / 3 of the translation mode of a sphere, so the deflated
matrix is as well conditioned as S on the complement.  (A bordered system
[S n; (Wn)^T 0] has the same solution but a partial-pivoting LU growth of ~1e5 on fine
meshes.)  The system is equilibrated (row, then column max-norm scaling), factorised once
by LU and solved with iterative refinement; the refinement steps and the final residual
are recorded.

**Thin necks: the compartment pressure.**  A body made of bulbs joined by a thin tube (a
tethered vesicle: mother and daughter) has, besides n, a near-null mode of the single
layer: a uniform normal traction on one compartment balanced on the other, i.e. a
difference of interior pressure between the bulbs.  Its only effect is a Poiseuille flow
through the tube, whose flux is ~ r^4 / L of the pressure difference (tube radius r, length
L), so the singular value of that mode falls as r^4 / L (3.7e-10 of the largest at r =
0.0072, L = 6.24, where r^4 / L = 4.4e-10; ``studies/stall_diagnosis.py``).  The solve then
determines the mode's amplitude only to ~ eps / sigma: a noise that grows without bound as
the tube thins.  The continuum solution has a uniform interior pressure (the fluid inside a
translating rigid body is at rest in its frame).  With ``uniform_pressure`` that physics
fixes the mode: for every thin neck (:func:`compartments`) the near-null direction v is
found by two steps of inverse iteration from the uniform normal traction on the far
compartment, and the solution is moved along v until the interior pressures at the bulbs'
centres (:func:`axis_pressure_rows`) are equal, if the mode is near-null (its gain below
:data:`NEAR_NULL`; a wide neck's is not).  The move changes S t by sigma |c|: at
rounding level (the residual is recorded before and after).

The traction t_rig is the force per area the fluid exerts on the body (docs/theory.md,
t = -(3/2) e_z on the unit sphere); ``drag = -Int t_z dS`` (6 pi for the unit sphere).
The rigid-body velocity U of a vesicle then follows from force balance, U = -Bo V / D.
"""
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .quadrature import gauss_legendre, interpolation_matrix
from .single_layer import single_layer_matrix

#: a neck is thin (its compartments get the uniform-pressure condition) when its radius is
#: below this fraction of the smaller of the two bulbs it joins
NECK_RATIO = 0.5
#: ... and when its compartment mode is near-null: a unit of the mode changes the velocity
#: on S by less than this fraction of what a unit of the solution does.  Below it the
#: mode's rounding noise, ~ eps / gain, exceeds ~2e-9.  A neck just below NECK_RATIO on a
#: pear-shaped vesicle is not near-null (gain 2.1e-4 at Delta = 0.5, Bo = 240): its mode is
#: well determined, and the move (there 0.87 of max |t|) would break S t = e_z (to 4.4e-4)
NEAR_NULL = 1e-7
#: sub-panels per panel of the interior-pressure quadrature (the bulb centres lie at a
#: bulb radius from the surface, panels may be longer)
PRESSURE_SUBPANELS = 4
#: GMRES of the inverse iteration on a preconditioned operator
#: (:meth:`PreconditionedResistance.inverse`): its relative tolerance, and the largest
#: backward error accepted before the shape's own LU is used instead
INVERSE_RTOL = 1e-10
INVERSE_BACKWARD_ERROR = 1e-12


@dataclass
class RigidTraction:
    """Result of a resistance solve; arrays at the meridian nodes (panel order)."""

    traction_r: np.ndarray
    traction_z: np.ndarray
    drag: float
    null_component: float    # Int t.n dS / Int |t| dS (zero by construction)
    residual: float          # max |S t - e_z| on the nodes
    refinement_steps: int
    n_unknowns: int
    compartments: int = 1           # bulbs joined by thin necks (uniform_pressure only)
    pressure_correction: float = 0.0   # max |move along the near-null modes| / max |t|
    pressure_mismatch: float = 0.0     # max interior-pressure difference before the move
    residual_uncorrected: float = np.nan   # max |S t - e_z| before the move
    krylov_iterations: int = 0         # GMRES iterations (PreconditionedResistance only)
    neck_gain: float = np.nan          # smallest compartment-mode gain of the necks found


def deflation(mer):
    """(alpha, W, n) of the rank-one deflation of the meridian ``mer`` (module docstring):
    the quadrature weights W and the normal n stacked [r; z]."""
    nr, nz = mer.normal
    w = (2.0 * np.pi * mer.r * mer.ds).ravel()
    area = float(np.sum(w))
    alpha = (2.0 / 3.0) * np.sqrt(area / (4.0 * np.pi)) / area
    return alpha, np.concatenate([w, w]), np.concatenate([nr.ravel(), nz.ravel()])


def deflated_single_layer(mer, S=None):
    """(S + alpha n (W n)^T, W, n) of the meridian ``mer``: the deflated single layer, the
    quadrature weights and the normal, stacked [r; z]."""
    S = single_layer_matrix(mer) if S is None else S
    alpha, weights, normal = deflation(mer)
    return S + alpha * np.outer(normal, weights * normal), weights, normal


class ResistanceOperator:
    """LU factorisation of the deflated, equilibrated single layer of one shape."""

    def __init__(self, mer, S=None):
        self.mer = mer
        self.S = single_layer_matrix(mer) if S is None else S
        N = mer.n_nodes
        deflated, self.weights, self.normal = deflated_single_layer(mer, self.S)
        self.row_scale = 1.0 / np.max(np.abs(deflated), axis=1)
        scaled = deflated * self.row_scale[:, None]
        self.col_scale = 1.0 / np.max(np.abs(scaled), axis=0)
        scaled *= self.col_scale[None, :]
        self.deflated = deflated
        self.lu = scipy.linalg.lu_factor(scaled, check_finite=False)
        self.n_nodes = N

    def matvec(self, v):
        """The deflated operator applied to v."""
        return self.deflated @ v

    def apply_inverse(self, v):
        """The factorised deflated operator's inverse applied to v (no refinement)."""
        return scipy.linalg.lu_solve(self.lu, v * self.row_scale,
                                     check_finite=False) * self.col_scale

    def apply_inverse_transpose(self, v):
        """Its transpose's inverse applied to v."""
        return scipy.linalg.lu_solve(self.lu, v / self.col_scale, trans=1,
                                     check_finite=False) / self.row_scale

    def transpose_inverse(self, v):
        """The transposed deflated operator's inverse applied to v: A^-T v (whereas
        :meth:`apply_inverse_transpose` is R^-2 A^-T C^-2 v, R and C the row and column
        scales: the transpose of the equilibrated matrix's inverse, in A's variables)."""
        return scipy.linalg.lu_solve(self.lu, v * self.col_scale, trans=1,
                                     check_finite=False) * self.row_scale

    # this shape's own inverses, for the inverse iteration of :func:`equalise_pressures`
    inverse = apply_inverse
    inverse_transpose = apply_inverse_transpose

    def solve(self, rhs, max_refinement=3):
        """Solve the deflated system for the velocity ``rhs`` = [u_r; u_z] at the nodes.

        Returns (density, steps, residual) with residual = max |S t - rhs| of the
        undeflated operator (meaningful when rhs has no normal-flux component).
        """
        rhs = np.asarray(rhs, dtype=float)

        apply_inverse = self.apply_inverse
        t = apply_inverse(rhs)
        res = rhs - self.deflated @ t
        norm = np.max(np.abs(res))
        steps = 0
        for _ in range(max_refinement):
            cand = t + apply_inverse(res)
            cres = rhs - self.deflated @ cand
            cnorm = np.max(np.abs(cres))
            if not cnorm < 0.5 * norm:
                if cnorm < norm:
                    t, norm = cand, cnorm
                    steps += 1
                break
            t, res, norm = cand, cres, cnorm
            steps += 1
        residual = float(np.max(np.abs(self.S @ t - rhs)))
        return t, steps, residual


class PreconditionedResistance:
    """The deflated single layer of a shape solved by GMRES, preconditioned by the LU of a
    nearby shape's operator (a :class:`ResistanceOperator` on the same nodes).

    Along an outer iteration the shape changes little, so the preconditioned operator is
    the identity but for a few outlying eigenvalues and GMRES converges in a few
    iterations: a matrix product and a triangular solve each, against an LU of (2 N)^3
    flops.  If it does not reach ``rtol`` in ``max_iter`` iterations the operator is
    factorised after all (``fallback``, which the caller may keep as the next
    preconditioner).  :meth:`apply_inverse` and :meth:`apply_inverse_transpose` are the
    preconditioner's (an approximate inverse).
    """

    def __init__(self, mer, preconditioner, S=None, rtol=1e-15, max_iter=40):
        if preconditioner.n_nodes != mer.n_nodes:
            raise ValueError("the preconditioner must be an operator on the same nodes")
        self.mer = mer
        self.S = single_layer_matrix(mer) if S is None else S
        self.n_nodes = mer.n_nodes
        self.alpha, self.weights, self.normal = deflation(mer)
        self.preconditioner = preconditioner
        self.rtol, self.max_iter = rtol, max_iter
        self.fallback = None
        self.iterations = 0

    def matvec(self, v):
        return self.S @ v + self.alpha * self.normal * np.dot(self.weights * self.normal, v)

    def apply_inverse(self, v):
        return self.preconditioner.apply_inverse(v)

    def apply_inverse_transpose(self, v):
        return self.preconditioner.apply_inverse_transpose(v)

    def rmatvec(self, v):
        """The transpose of the deflated operator applied to v."""
        return self.S.T @ v + self.alpha * self.weights * self.normal * np.dot(self.normal, v)

    def inverse(self, v):
        """This shape's deflated operator's inverse applied to v, as
        :meth:`ResistanceOperator.inverse` (GMRES preconditioned by the nearby shape's LU;
        this shape's LU, ``fallback``, if GMRES does not converge).  Unlike
        :meth:`apply_inverse` it resolves this shape's own near-null modes: on a thin
        neck (singular value ~2e-13 at r = 0.0017) the preconditioner's modes, of a shape
        1e-8 away, are not near-null here (gain ~2e-7; docs/theory.md, "Thin tethers")."""
        return self._exact(v, False)

    def inverse_transpose(self, v):
        """As :meth:`ResistanceOperator.inverse_transpose` for this shape (the
        preconditioner's row and column scales, which depend on the entries' magnitudes
        only)."""
        p = self.preconditioner
        return self._exact(v / p.col_scale ** 2, True) / p.row_scale ** 2

    def _exact(self, v, transpose):
        if self.fallback is None:
            p = self.preconditioner
            matvec, precondition = ((self.rmatvec, p.transpose_inverse) if transpose
                                    else (self.matvec, p.apply_inverse))
            x, _ = _gmres_right(matvec, precondition, v, INVERSE_RTOL, self.max_iter)
            # a near-null solve's residual has a rounding floor of ~eps |A| |x| (up to
            # 2e-2 of |v| for the LU at r = 0.0017): the test is on the backward error
            if self._backward_error(v, matvec(x), x) <= INVERSE_BACKWARD_ERROR:
                return x
            self.fallback = ResistanceOperator(self.mer, self.S)
        f = self.fallback
        if transpose:
            return f.transpose_inverse(v)
        return f.inverse(v)

    def _backward_error(self, v, Ax, x):
        """||v - A x|| / (||A||_F ||x|| + ||v||), 2-norms."""
        if getattr(self, "_norm", None) is None:
            self._norm = np.sqrt(np.sum(self.S * self.S)) + self.alpha * np.linalg.norm(
                self.normal) * np.linalg.norm(self.weights * self.normal)
        return np.linalg.norm(v - Ax) / (self._norm * np.linalg.norm(x) + np.linalg.norm(v))

    def solve(self, rhs):
        """As :meth:`ResistanceOperator.solve`: (density, iterations, residual)."""
        rhs = np.asarray(rhs, dtype=float)
        t, its = _gmres_right(self.matvec, self.preconditioner.apply_inverse, rhs,
                              self.rtol, self.max_iter)
        self.iterations = its
        res = np.max(np.abs(rhs - self.matvec(t)))
        if not res <= 1e2 * np.finfo(float).eps * np.max(np.abs(rhs)):
            self.fallback = ResistanceOperator(self.mer, self.S)
            t, _, _ = self.fallback.solve(rhs)
        residual = float(np.max(np.abs(self.S @ t - rhs)))
        return t, its, residual


def _gmres_right(matvec, precondition, b, rtol, max_iter):
    """GMRES (modified Gram-Schmidt, no restart) on A M^-1 y = b, x = M^-1 y; x0 = M^-1 b.

    Returns (x, iterations)."""
    x0 = precondition(b)
    r0 = b - matvec(x0)
    beta = np.linalg.norm(r0)
    if beta <= rtol * np.linalg.norm(b):
        return x0, 0
    n = b.size
    Q = np.zeros((max_iter + 1, n))
    Z = np.zeros((max_iter, n))
    Hm = np.zeros((max_iter + 1, max_iter))
    Q[0] = r0 / beta
    k = 0
    for k in range(max_iter):
        Z[k] = precondition(Q[k])
        w = matvec(Z[k])
        for i in range(k + 1):
            Hm[i, k] = np.dot(Q[i], w)
            w -= Hm[i, k] * Q[i]
        Hm[k + 1, k] = np.linalg.norm(w)
        e = np.zeros(k + 2)
        e[0] = beta
        y, *_ = np.linalg.lstsq(Hm[:k + 2, :k + 1], e, rcond=None)
        est = np.linalg.norm(Hm[:k + 2, :k + 1] @ y - e)
        if Hm[k + 1, k] == 0.0 or est <= rtol * np.linalg.norm(b):
            break
        Q[k + 1] = w / Hm[k + 1, k]
    return x0 + y @ Z[:k + 1], k + 1


def rigid_traction(mer, S=None, operator=None, uniform_pressure=False):
    """Traction on the rigid body of meridian ``mer`` translating with velocity e_z.

    With ``uniform_pressure`` the near-null compartment modes of thin necks are fixed by
    equal interior pressures (module docstring; a body without a thin neck is unaffected).
    """
    op = ResistanceOperator(mer, S) if operator is None else operator
    N = mer.n_nodes
    rhs = np.zeros(2 * N)
    rhs[N:] = 1.0
    t, steps, residual = op.solve(rhs)
    extra = {}
    if isinstance(op, PreconditionedResistance):
        extra["krylov_iterations"] = steps
    if uniform_pressure:
        t, fields = equalise_pressures(op, mer, t)
        extra.update(fields)
        if extra["compartments"] > 1:
            extra["residual_uncorrected"] = residual
            residual = float(np.max(np.abs(op.S @ t - rhs)))
    w = op.weights[:N]
    drag = -float(np.sum(w * t[N:]))
    null = float(np.sum(op.weights * op.normal * t) / np.sum(op.weights * np.abs(t)))
    return RigidTraction(traction_r=t[:N].reshape(mer.r.shape),
                         traction_z=t[N:].reshape(mer.r.shape), drag=drag,
                         null_component=null, residual=residual,
                         refinement_steps=steps, n_unknowns=2 * N, **extra)


def compartments(mer, neck_ratio=NECK_RATIO):
    """The bulbs of a meridian joined by thin necks, from the front pole.

    Returns (centres, necks): the axial positions z of the bulbs' widest points and of the
    necks between them (one fewer).  Bulbs are the local maxima of r at the nodes; a local
    minimum between two of them is a thin neck when r there is below ``neck_ratio`` times
    the smaller bulb's radius; of bulbs not separated by a thin neck the widest is kept.
    """
    r, z = mer.r.ravel(), mer.z.ravel()
    peaks = [i for i in range(1, r.size - 1) if r[i] >= r[i - 1] and r[i] > r[i + 1]]
    if not peaks:
        return np.array([z[np.argmax(r)]]), np.array([])
    bulbs, necks = [peaks[0]], []
    for p in peaks[1:]:
        a = bulbs[-1]
        k = a + int(np.argmin(r[a:p + 1]))
        if r[k] < neck_ratio * min(r[a], r[p]):
            bulbs.append(p)
            necks.append(k)
        elif r[p] > r[a]:
            bulbs[-1] = p            # the same compartment: keep its widest point
    return z[bulbs], z[necks]


def axis_pressure_rows(mer, z_axis, subpanels=PRESSURE_SUBPANELS):
    """Rows P (len(z_axis), 2 N): P @ [t_r; t_z] is the pressure of the single layer
    u = -(1/(8 pi)) Int G . t dS at the axis points (0, z_axis) (off the surface).

    The Stokeslet's pressure is 2 d . f / |d|^3 (d = x0 - x); on the axis its ring
    integral is exact, 2 pi r (-r t_r + (z0 - z) t_z) (2 / |d|^3); along the meridian each
    panel's interpolant is integrated on ``subpanels`` sub-panels with its own
    Gauss-Legendre rule.  For t = n on a closed surface the interior pressure is 1.
    """
    n = mer.n
    xq, wq = gauss_legendre(n)
    edges = np.linspace(-1.0, 1.0, subpanels + 1)
    u = np.concatenate([0.5 * (a + b) + 0.5 * (b - a) * xq for a, b in zip(edges[:-1],
                                                                              edges[1:])])
    wu = np.concatenate([0.5 * (b - a) * wq for a, b in zip(edges[:-1], edges[1:])])
    E = interpolation_matrix(n, u)                       # (n sub, n)
    rq, zq = mer.r @ E.T, mer.z @ E.T                    # (P, n sub)
    speed = np.hypot(mer.dr @ E.T, mer.dz @ E.T)
    ring = 2.0 * np.pi * rq * speed * wu[None, :]
    z_axis = np.atleast_1d(np.asarray(z_axis, dtype=float))
    out = np.empty((len(z_axis), 2 * mer.n_nodes))
    for i, z0 in enumerate(z_axis):
        dz = z0 - zq
        kern = -(1.0 / (8.0 * np.pi)) * ring * 2.0 / (rq * rq + dz * dz) ** 1.5
        # back to the node values through the interpolation matrix, panel by panel
        out[i, :mer.n_nodes] = ((kern * -rq) @ E).ravel()
        out[i, mer.n_nodes:] = ((kern * dz) @ E).ravel()
    return out


def equalise_pressures(op, mer, t, neck_ratio=NECK_RATIO, inverse_steps=2,
                       near_null=NEAR_NULL):
    """Move the solution t of the deflated system along the near-null compartment modes
    until the interior pressures at the bulbs' centres are equal (module docstring).

    A neck of :func:`compartments` is corrected only if its mode's gain, |A v| / |v| over
    |A t| / |t| (A the deflated operator, v the mode), is below ``near_null``.  Returns
    (t, dict of the RigidTraction fields compartments (1 + the necks corrected),
    pressure_correction, pressure_mismatch, neck_gain)."""
    centres, necks = compartments(mer, neck_ratio)
    info = dict(compartments=1)
    if len(necks) == 0:
        return t, info
    nr, nz = mer.normal
    normal = np.concatenate([nr.ravel(), nz.ravel()])
    z2 = np.concatenate([mer.z.ravel(), mer.z.ravel()])
    # the uniform normal traction beyond each neck, then inverse iteration toward the
    # near-null right singular vectors (their singular values are well separated from the
    # rest: a factor ~180 at r = 0.0072, ~5000 at r = 0.0017), by this shape's own
    # inverses: a preconditioner's near-null modes are not this shape's
    # (:meth:`PreconditionedResistance.inverse`)
    modes = []
    for zn in necks:
        v = np.where(z2 > zn, normal, 0.0)
        for _ in range(inverse_steps):
            v = op.inverse(op.inverse_transpose(v))
            v /= np.linalg.norm(v)
        modes.append(v)
    solution_gain = np.linalg.norm(op.matvec(t)) / np.linalg.norm(t)
    gains = [np.linalg.norm(op.matvec(v)) / solution_gain for v in modes]
    thin = [k for k, g in enumerate(gains) if g < near_null]
    info.update(neck_gain=float(min(gains)), compartments=len(thin) + 1)
    if not thin:
        return t, info
    V, _ = np.linalg.qr(np.column_stack([modes[k] for k in thin]))
    P = axis_pressure_rows(mer, centres)
    # pressure differences across the corrected necks (neck k joins bulbs k and k + 1)
    D = np.array([P[k + 1] - P[k] for k in thin])
    mismatch = D @ t
    coef = np.linalg.solve(D @ V, -mismatch)
    move = V @ coef
    info.update(pressure_correction=float(np.max(np.abs(move)) / np.max(np.abs(t))),
                pressure_mismatch=float(np.max(np.abs(mismatch))))
    return t + move, info
