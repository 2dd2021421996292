"""Jacobians of the grid velocity of a run's state, and what each does to ROS2 trial steps
and to backward-Euler solves: would an exact Jacobian let the grid stepper take long
steps on the Fig. 1 run's slow drift (``studies/exact_jacobian_probe.py``)?

X = [r; z] are the grid values, V(X) the grid velocity with the tension solved
(tether.evolve.frame.Frame).
Three Jacobians dV/dX (docs/dynamics.md):

* W, the W-method's: the force linearised exactly, the single-layer kernel frozen,
  tension increment from the linearised constraint: W = Z - S T A^-1 Div Z;
* J_fd, plain one-sided differences of V (2N velocity solves, eps = 1e-7);
* J_ex = W + P K, K = d(S(X) Df)/dX at fixed traction by one-sided differences (smooth in
  X, so accurate: 2N single-layer assemblies) and P = I - S T A^-1 Div the projection
  that keeps the velocity increment divergence-free.  The term from the shape dependence
  of the divergence operator is left out (it acts on the co-moving velocity, ~1e-2).
* J_band5, J_band20: the same with K cut to the band |i - j| <= 5 or 20 of node indices,
  computed by coloured differences (the nodes j = c mod 2b + 1 displaced together:
  2 (2b + 1) assemblies), the cheap version one could afford at every few steps.

Everything is in the centroid pressure gauge (``pressure = "none"``: Df with Bo z n, z from
the centroid), the W this probe examines (docs/dynamics.md, "The pressure gauge").
"""
import time

import numpy as np
import scipy.linalg
import scipy.sparse.linalg as spla

from .frame import Frame
from .mechanics import grid_velocity, kernel_derivative
from .scheme import ROS2
from .settings import EvolveError
from .spectral import basis

#: step sizes of the ROS2 trials and of the backward-Euler solves; half-widths of the
#: banded kernel derivatives
ROS_STEPS = (1.5e-3, 6e-3, 2e-2, 5e-2, 1e-1, 3e-1)
NEWTON_STEPS = (3e-3, 3e-2)
BANDS = (5, 20)


def banded_kernel_derivative(B, X0, Df, band, eps=1e-7):
    """K_ij = d(S_g(X) Df)_i / dX_j at fixed grid traction Df for node distance
    |i - j| <= band (rows and columns of both coordinates), else 0.  The nodes of one
    colour (j = c mod 2 band + 1) are displaced together, so the rows near node j also
    see the far field of the others of its colour (:meth:`Probe.jacobians` measures the
    resulting Frobenius error against the full K)."""
    N = B.N
    u0 = grid_velocity(B, X0[:N], X0[N:], Df)
    nodes = np.arange(N)
    width = 2 * band + 1
    K = np.zeros((2 * N, 2 * N))
    for coord in (0, 1):
        for colour in range(min(width, N)):
            cols = nodes[colour::width]
            X = X0.copy()
            X[coord * N + cols] += eps
            du = (grid_velocity(B, X[:N], X[N:], Df) - u0) / eps
            for j in cols:
                rows = nodes[max(0, j - band):j + band + 1]
                K[rows, coord * N + j] = du[rows]
                K[N + rows, coord * N + j] = du[N + rows]
    return K


#: the pressure gauge of every frame here
PRESSURE = "none"


class Probe:
    """The state, its velocity map and its normals."""

    def __init__(self, rec):
        st = rec.state
        self.bond = rec.bond
        self.B = basis(st.N, rec.settings.q, rec.settings.n)
        self.N = self.B.N
        self.X0 = np.concatenate([st.r, st.z])
        self.frame = Frame(self.B, st.r, st.z, self.bond, 0.0, pressure=PRESSURE)
        self.U0 = self.frame.diagnostics()["velocity"]
        self.shift = np.concatenate([np.zeros(self.N), np.ones(self.N)])
        self.n_r, self.n_z = self.frame.terms0["n_r"], self.frame.terms0["n_z"]
        self.evaluations = 0

    def velocity(self, X):
        """Grid velocity in the frame moving with the initial U (translation is neutral)."""
        self.evaluations += 1
        N = self.N
        return (Frame(self.B, X[:N], X[N:], self.bond, 0.0, pressure=PRESSURE).u
                - self.U0 * self.shift)

    def normal_max(self, e):
        """max_j |e . n| of a grid displacement ``e``."""
        N = self.N
        return float(np.max(np.abs(e[:N] * self.n_r + e[N:] * self.n_z)))

    def jacobians(self):
        """({W, J_fd, J_ex, J_band<b>: the Jacobians of the module docstring}, {seconds of
        each and the banded K's relative Frobenius error})."""
        fr, N = self.frame, self.N
        Z, _ = fr.jacobian()
        W = Z - self.tension_response(Z)
        t0 = time.perf_counter()
        u0 = self.velocity(self.X0)
        J_fd = np.empty((2 * N, 2 * N))
        for j in range(2 * N):
            X = self.X0.copy()
            X[j] += 1e-7
            J_fd[:, j] = (self.velocity(X) - u0) / 1e-7
        seconds_fd = time.perf_counter() - t0
        t0 = time.perf_counter()
        K = kernel_derivative(self.B, fr.r, fr.z, fr.Df)
        seconds_k = time.perf_counter() - t0
        M = dict(W=W, J_fd=J_fd, J_ex=self.with_kernel(W, K))
        seconds = dict(J_fd=seconds_fd, K=seconds_k)
        for band in BANDS:
            t0 = time.perf_counter()
            K_band = banded_kernel_derivative(self.B, self.X0, fr.Df, band)
            seconds[f"K_band{band}"] = time.perf_counter() - t0
            M[f"J_band{band}"] = self.with_kernel(W, K_band)
            seconds[f"K_band{band}_frobenius_error"] = float(np.linalg.norm(K_band - K)
                                                            / np.linalg.norm(K))
        return M, seconds

    def tension_response(self, M):
        """S T A^-1 Div M: the velocity of the tension increment that makes the velocity
        increment M dX divergence-free (so M - tension_response(M) is P M)."""
        fr = self.frame
        if not hasattr(self, "_tension_lu"):
            self._tension_lu = scipy.linalg.lu_factor(fr.A)
        return fr.SgT @ scipy.linalg.lu_solve(self._tension_lu, fr.Div @ M)

    def with_kernel(self, W, K):
        """W + P K: the kernel derivative with the tension increment it implies."""
        return W + K - self.tension_response(K)

    def leading_eigenvalues(self, M, count=5):
        """The ``count`` eigenvalues of M with the largest real part, and where their
        eigenvectors peak (node, r, z, share of the normal component)."""
        N = self.N
        lam, vec = np.linalg.eig(M)
        rows = []
        for k in np.argsort(-lam.real)[:count]:
            v = vec[:, k]
            node = int(np.argmax(np.abs(v[:N]) + np.abs(v[N:])))
            normal = v[:N] * self.n_r + v[N:] * self.n_z
            rows.append(dict(re=float(lam[k].real), im=float(lam[k].imag), node=node,
                             r=float(self.X0[node]), z=float(self.X0[N + node]),
                             normal_share=float(np.linalg.norm(normal) / np.linalg.norm(v))))
        return rows

    def ros2(self, X, h, M, u=None):
        """One ROS2 step with the dense Jacobian M: (new X, error estimate)."""
        lu = scipy.linalg.lu_factor(np.eye(len(X)) - ROS2.gamma * h * M)
        return ROS2.step(lambda v: scipy.linalg.lu_solve(lu, v), self.velocity, X, h,
                         self.velocity(X) if u is None else u)

    def ros2_trials(self, M):
        """Per step size of :data:`ROS_STEPS`: ROS2's error estimate with the Jacobian M
        against the difference to two half steps (or why the step failed)."""
        rows = []
        u0 = self.velocity(self.X0)
        for h in ROS_STEPS:
            # a step too long gives a non-finite shape, which the velocity reports as a
            # failure (EvolveError): the arithmetic on it on the way is not worth a warning
            try:
                with np.errstate(invalid="ignore", over="ignore"):
                    X1, e = self.ros2(self.X0, h, M, u0)
                    Xa, _ = self.ros2(self.X0, 0.5 * h, M, u0)
                    Xb, _ = self.ros2(Xa, 0.5 * h, M)
                rows.append(dict(h=h, estimate=self.normal_max(e),
                                 two_half_steps=self.normal_max(X1 - Xb)))
            except (EvolveError, ValueError, np.linalg.LinAlgError) as exc:
                rows.append(dict(h=h, failed=str(exc)))
        return rows

    def backward_euler(self, h, newton=4, restart=60, cycles=3):
        """X = X0 + h V(X) by Newton-Krylov; the residual's normal part per iteration."""
        N, fr, X0 = self.N, self.frame, self.X0
        self.evaluations = 0
        t0 = time.perf_counter()

        def precondition(v):
            return fr.stage_solve(h, v)

        X = X0 + h * self.velocity(X0)
        history = []
        for _ in range(newton):
            uX = self.velocity(X)
            F = X - X0 - h * uX
            history.append(dict(normal_residual=self.normal_max(F),
                                evaluations=self.evaluations))
            if history[-1]["normal_residual"] < 1e-9:
                break

            def product(y):
                v = precondition(y)
                eps = 1e-7 / max(np.max(np.abs(v)), 1e-300)
                return v - h * (self.velocity(X + eps * v) - uX) / eps

            iterations = [0]

            def count(_):
                iterations[0] += 1

            y, info = spla.gmres(spla.LinearOperator((2 * N, 2 * N), matvec=product), -F,
                                 rtol=1e-4, restart=restart, maxiter=cycles, callback=count,
                                 callback_type="pr_norm")
            history[-1].update(gmres_iterations=iterations[0], gmres_converged=info == 0)
            X = X + precondition(y)
        return dict(h=h, newton=history, seconds=time.perf_counter() - t0)
