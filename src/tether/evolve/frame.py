"""Everything at one shape of the time stepper: single layer, tension, velocity, the
W-method's Jacobian and stage solves, and the diagnostics of the shape."""
import numpy as np
import scipy.linalg

from ..bie.quadrature import differentiation_matrix, gauss_legendre
from ..bie.single_layer import single_layer_matrix
from .mechanics import divergence_operator, divergence_shape_derivative, grid_single_layer, \
    kernel_derivative, meridian, normal_derivative, normal_rotation, shape_terms, \
    tension_operator
from .settings import EvolveError


#: how the frame removes the uniform normal traction c n that drives no flow
#: (docs/dynamics.md, "The pressure gauge"): "rear" (n . Df = 0 at the rear-pole node),
#: "fit" (the weighted mean of n . Df that makes the frozen-kernel W closest to the exact
#: Jacobian zero: Frame.fit_weights), "front" (n . Df = 0 at the front-pole node), "mean"
#: (Int n . Df dA = 0), "subtracted" (the single layer with the singularity subtraction
#: S[n] = 0 on the grid, which no uniform normal traction reaches), "none" (Df as given:
#: Bo (z - z_ref) n with the z_ref passed)
PRESSURE_GAUGES = ("rear", "fit", "front", "mean", "subtracted", "none")
DEFAULT_PRESSURE_GAUGE = "rear"


class Frame:
    """Everything at one shape: single layer, tension solve, velocity and diagnostics.

    ``zref`` and ``shift`` put Bo (z - z_ref) n + shift n in the traction jump; with any
    ``pressure`` gauge but "none" the frame then adds the uniform normal traction that the
    gauge fixes, so the velocity, the tension, W and the exact Jacobian do not depend on
    them (``self.shift``: the uniform normal traction in the Df used)."""

    def __init__(self, B, r, z, bond, zref, gauge="none", jacobian_correction=None,
                 pressure=DEFAULT_PRESSURE_GAUGE, shift=0.0, gauge_weights=None):
        if pressure not in PRESSURE_GAUGES:
            raise ValueError(f"pressure gauge must be one of {PRESSURE_GAUGES}, got "
                             f"{pressure!r}")
        self.B, self.r, self.z, self.bond, self.zref = B, r, z, bond, zref
        self.pressure = pressure
        self.jacobian_correction = jacobian_correction
        N = B.N
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(z))):
            raise EvolveError("non-finite node coordinates")
        self.terms0 = shape_terms(B, r, z, np.zeros(N), bond, zref, shift=shift)
        self.normal = np.concatenate([self.terms0["n_r"], self.terms0["n_z"]])
        self.mer = meridian(B, r, z)
        self.S_gl = single_layer_matrix(self.mer)
        self.S_plain = grid_single_layer(B, self.S_gl)
        self.S_normal = self.S_plain @ self.normal       # S_g n: 0 in the continuum
        if pressure == "subtracted":
            # (S_sub Df)_i = (S_g Df)_i - (S_g n)_i (n_i . Df_i): exact for S[n] = 0, and
            # blind to any c n on the grid
            self.Sg = self.S_plain - self.S_normal[:, None] * np.tile(self._normal_rows(), (2, 1))
        else:
            self.Sg = self.S_plain
        self.T = tension_operator(B, self.terms0)
        self.Div = divergence_operator(B, r, self.terms0)
        self.SgT = self.Sg @ self.T
        self.A = self.Div @ self.SgT
        self.gauge = gauge
        self.w_area = 2.0 * np.pi * r * self.terms0["g"] * B.w_odd
        F = self.terms0["Df"]
        # the tension of F + c n is g0 + c g1 (linear in c): one solve for both, then c
        # from the gauge's condition on n . Df
        G = self._solve_tension(np.column_stack([-self.Div @ (self.Sg @ F),
                                                 -self.Div @ self.S_normal_op()]))
        self.gauge_weights = self._gauge_weights(gauge_weights)
        c = self._gauge_shift(F, G)
        self.shift = float(shift + c)
        if c:
            F = F + c * self.normal
            self.terms0["Df"] = F
        self.gamma = G[:, 0] + c * G[:, 1]
        self.Df = F + self.T @ self.gamma
        self.u = self.Sg @ self.Df
        if not np.all(np.isfinite(self.u)):
            raise EvolveError("non-finite velocity (tension solve failed)")
        self._lu = {}
        # W-method modification (set by the stepper): a low-rank correction of W on its
        # real positive modes, see positive_modes(), mode_correction() and stage_solve()
        self.deflation = None
        self._woodbury = {}

    def _normal_rows(self):
        """(N, 2N): Df -> n . Df at the nodes."""
        return np.hstack([np.diag(self.terms0["n_r"]), np.diag(self.terms0["n_z"])])

    def S_normal_op(self):
        """The frame's single layer applied to n (0 with the subtraction)."""
        return self.Sg @ self.normal

    def normal_traction(self, Df=None):
        """n . Df at the nodes (of the frame's Df by default)."""
        Df = self.Df if Df is None else Df
        N = self.B.N
        return Df[:N] * self.terms0["n_r"] + Df[N:] * self.terms0["n_z"]

    def _gauge_weights(self, given):
        """The weights ell of the gauge's condition ell . (n . Df) = 0 (None for "none" and
        "subtracted"); ``given`` (for "fit") reuses weights computed on a nearby shape."""
        N = self.B.N
        if self.pressure in ("none", "subtracted"):
            return None
        if self.pressure == "fit":
            return self.fit_weights() if given is None else np.asarray(given, dtype=float)
        ell = np.zeros(N)
        if self.pressure == "rear":
            ell[-1] = 1.0
        elif self.pressure == "front":
            ell[0] = 1.0
        else:
            ell = self.w_area / np.sum(self.w_area)
        return ell

    def fit_weights(self):
        """The least-squares weights: c n added to Df changes the frozen-kernel W by
        c P S_g dN (dN = d n / dX: the follower term of a pressure), which in the continuum
        the kernel derivative cancels; the weights omega (sum 1) give the c that makes
        that part smallest for the normal traction p = n . Df at hand,
        min_c || P S_g (diag(p) + c) dN ||_F, as c = -omega . p.  With dN = T_tau R
        (rank one per node, T_tau the tangents, R the rotation of the normal),
        omega_j = a_j^T Q b_j / ||Q||_F^2, a_j the columns of P S_g T_tau, b_j the rows
        of R, Q = P S_g dN."""
        N = self.B.N
        t = self.terms0
        X = self.S_plain[:, :N] * t["t_r"][None, :] + self.S_plain[:, N:] * t["t_z"][None, :]
        X = X - self.SgT @ self._solve_tension(self.Div @ X)
        R = normal_rotation(self.B, self.r, self.z)
        Q = X @ R
        return np.einsum("jn,jn->j", X.T @ Q, R) / np.sum(Q * Q)

    def _gauge_shift(self, F, G):
        """The uniform normal traction c the pressure gauge adds to F (tension G[:, 0] +
        c G[:, 1]): the root of the gauge's linear condition ell . (n . Df) = 0."""
        ell = self.gauge_weights
        if ell is None:
            return 0.0
        p0 = self.normal_traction(F + self.T @ G[:, 0])
        p1 = 1.0 + self.normal_traction(self.T @ G[:, 1])
        return float(-(ell @ p0) / (ell @ p1))

    def tension_system(self):
        """The matrix of the tension solve: A, or with gauge "mean" A bordered by the area
        weights (the mean tension fixed; one extra unknown and equation)."""
        if self.gauge != "mean":
            return self.A
        N = self.B.N
        K = np.zeros((N + 1, N + 1))
        K[:N, :N] = self.A
        K[:N, N] = self.w_area
        K[N, :N] = self.w_area
        return K

    def _solve_tension(self, rhs):
        """A^-1 rhs (with gauge "mean" through the bordered system) for a vector or for a
        matrix of right-hand sides (N, m)."""
        if self.gauge == "mean":
            N = self.B.N
            pad = np.zeros((1,) + np.shape(rhs)[1:])
            return np.linalg.solve(self.tension_system(), np.concatenate([rhs, pad]))[:N]
        return np.linalg.solve(self.A, rhs)

    # -- diagnostics
    def diagnostics(self):
        """Velocity U of the centroid, co-moving velocity, shape-change rate, divergence,
        energy, area, volume, length, neck radius, centroid of this shape."""
        B, mer = self.B, self.mer
        N, M = B.N, B.M
        t = self.terms0
        ur, uz = self.u[:N], self.u[N:]
        Dfgl = np.concatenate([B.Es0 @ self.Df[:N], B.Ec0 @ self.Df[N:]])
        ugl = self.S_gl @ Dfgl
        if self.pressure == "subtracted":
            ngl = np.concatenate([B.Es0 @ t["n_r"], B.Ec0 @ t["n_z"]])
            ugl = ugl - (self.S_gl @ ngl) * np.tile(B.Ec0 @ self.normal_traction(), 2)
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
                    length=float(np.sum(mer.ds)), min_radius=min_radius(mer),
                    zc=float(np.pi * np.sum(gl_weights(B) * mer.r.ravel() ** 2 * mer.z.ravel()
                                            * mer.dz.ravel()) / vol))

    # -- W-method stage solves
    def jacobian(self):
        """(Z, Div Z): the W-method's velocity Jacobian at fixed tension with the kernel
        frozen, Z = S_g dDf/dX (Df with the frame's uniform shift held: S_g n = 0 to
        rounding at the shape, so the shift's own variation carries no velocity), with the
        subtraction also its normal factors' derivative, plus ``jacobian_correction`` K if
        given (Z + K, Div Z + Div K), and its divergence."""
        if not hasattr(self, "_J"):
            self._J = shape_terms(self.B, self.r, self.z, self.gamma, self.bond,
                                  self.zref, with_jacobian=True, shift=self.shift)["jacobian"]
            self._Z = self.Sg @ self._J
            if self.pressure == "subtracted":
                self._Z -= self._subtraction_derivative(self._J)
            self._DZ = self.Div @ self._Z
            K = self.jacobian_correction
            if K is not None:
                self._Z = self._Z + K
                self._DZ = self._DZ + self.Div @ K
        return self._Z, self._DZ

    def _subtraction_derivative(self, J):
        """d[(S_g n) (n . Df)]/dX at frozen S_g and fixed tension: (S_g dn) p +
        (S_g n) dp, p = n . Df, dp = n . dDf + Df . dn (J = dDf/dX)."""
        B, N = self.B, self.B.N
        dnr, dnz = normal_derivative(B, self.r, self.z)
        p = self.normal_traction()
        dp = (self.terms0["n_r"][:, None] * J[:N] + self.terms0["n_z"][:, None] * J[N:]
              + self.Df[:N, None] * dnr + self.Df[N:, None] * dnz)
        return (np.tile(p, 2)[:, None] * (self.S_plain @ np.vstack([dnr, dnz]))
                + self.S_normal[:, None] * np.vstack([dp, dp]))

    def kernel_derivative(self, directions=None, eps=1e-7):
        """K D: the part of the exact velocity Jacobian that the W-method's frozen kernel
        leaves out, at fixed tension and traction (:func:`mechanics.kernel_derivative`);
        with the subtraction K[Df] - (n . Df) K[n], the normals of the subtraction held."""
        B = self.B
        if self.pressure != "subtracted":
            return kernel_derivative(B, self.r, self.z, self.Df, eps=eps,
                                     directions=directions)
        # as K[Df - p_0 n] - (p - p_0) K[n] with p_0 the rear pole's n . Df: both factors
        # are then free of any uniform part, which the one-sided differences would
        # otherwise amplify before it cancels
        p = self.normal_traction()
        both = kernel_derivative(B, self.r, self.z,
                                 np.column_stack([self.Df - p[-1] * self.normal, self.normal]),
                                 eps=eps, directions=directions)
        return both[..., 0] - np.tile(p - p[-1], 2)[:, None] * both[..., 1]

    def stage_lu(self, c):
        """LU factors (and row scaling) of the saddle-point stage matrix for c = g h."""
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

    def _saddle_solve(self, c, v):
        lu, scale = self.stage_lu(c)
        N = self.B.N
        rhs = np.zeros((len(scale),) + v.shape[1:])
        rhs[:2 * N] = v
        scale = scale.reshape((-1,) + (1,) * (v.ndim - 1))
        return scipy.linalg.lu_solve(lu, rhs * scale, check_finite=False)[:2 * N]

    def stage_solve(self, c, v):
        """The stage velocity k of (I - c W) k = v with the tension increment solved with
        it (the saddle-point system of :mod:`tether.evolve.stepper`).

        With ``deflation`` = (U, Wl) set, W is replaced by W' = W + U Wl^T, solved by the
        Sherman-Morrison-Woodbury formula on the LU of I - c W (exact for any U, Wl; the
        stepper builds U from W's positive modes, :meth:`positive_modes`, and the exact
        Jacobian along them, :meth:`mode_correction`; Evolver._deflation).  A W-method
        keeps its order for any W, so a correction computed a few steps earlier is still
        a valid one."""
        k = self._saddle_solve(c, v)
        if self.deflation is None:
            return k
        U, Wl = self.deflation
        if c not in self._woodbury:
            AU = self._saddle_solve(c, -c * U)
            cap = np.eye(U.shape[1]) + Wl.T @ AU
            self._woodbury = {c: (AU, np.linalg.inv(cap))}
        AU, cap_inv = self._woodbury[c]
        return k - AU @ (cap_inv @ (Wl.T @ k))

    def mode_correction(self, V):
        """(J - W) V (2N, m): what the exact Jacobian of the grid velocity adds to the
        frozen-kernel W along the directions V, J = W + P K - S T A^-1 D_u
        (docs/stability.md): the kernel's geometric derivative K V by m single-layer
        assemblies, the divergence's shape derivative D_u analytically."""
        B = self.B
        KV = self.kernel_derivative(V)
        Du = divergence_shape_derivative(B, self.r, self.z, self.u)
        mu = self._solve_tension(np.hstack([self.Div @ KV, Du @ V]))
        m = V.shape[1]
        return KV - self.SgT @ mu[:, :m] - self.SgT @ mu[:, m:]

    def mode_rates(self, lam, V, Wl):
        """The exact Jacobian's rates w_k . J v_k along W's eigenpairs (lam, V, Wl) of
        :meth:`positive_modes`: lam + w_k . (J - W) v_k."""
        return lam + np.sum(Wl * self.mode_correction(V), axis=0)

    def frozen_jacobian(self):
        """W = P Z (2N, 2N): the W-method's Jacobian as a matrix, Z projected on the
        velocities that keep div_s u = 0 at this shape (P = I - S T A^-1 Div)."""
        Z, DZ = self.jacobian()
        return Z - self.SgT @ self._solve_tension(DZ)

    def positive_modes(self, lam_min=10.0, count=4):
        """The real eigenvalues of W above ``lam_min`` (at most ``count``, largest first)
        with right and left eigenvectors (Wl^T V = I): (lam, V, Wl), or None.

        On a thin tether the frozen-kernel W has a large spurious positive eigenvalue at
        the rear pole (~1.2e3 on the Fig. 1 tether, where the exact Jacobian's rate along
        the mode is +38 to +76; docs/dynamics.md), which makes I - gamma h W singular at
        h = 1 / (gamma lam)."""
        lam, vl, vr = scipy.linalg.eig(self.frozen_jacobian(), left=True, right=True)
        real = np.abs(lam.imag) <= 1e-8 * np.maximum(np.abs(lam.real), 1.0)
        pick = np.nonzero(real & (lam.real > lam_min))[0]
        pick = pick[np.argsort(-lam.real[pick])][:count]
        if len(pick) == 0:
            return None
        V = vr[:, pick].real
        Wl = vl[:, pick].real
        Wl = Wl / np.sum(Wl * V, axis=0)          # w_k . v_k = 1 for each mode
        return lam.real[pick], V, Wl



def gl_weights(B):
    """Gauss-Legendre weights of all panel nodes of the basis B, flat (M,)."""
    return np.tile(gauss_legendre(B.n)[1], B.P)


def min_radius(mer):
    """Smallest local minimum of r(s) away from the poles (the neck), else NaN."""
    r = mer.r.ravel()
    i = np.nonzero((r[1:-1] < r[:-2]) & (r[1:-1] <= r[2:]))[0] + 1
    return float(np.min(r[i])) if len(i) else float("nan")



def centroid(B, mer):
    """Height of the volume centroid, pi Int r^2 z dz / V, of the meridian ``mer``."""
    return float(np.pi * np.sum(gl_weights(B) * mer.r.ravel() ** 2 * mer.z.ravel()
                                * mer.dz.ravel()) / mer.volume())
