"""Would an exact Jacobian let the Fig. 1 run take long steps on its slow drift?

Usage: python studies/exact_jacobian_probe.py --evolve data/full/evolve/fig1_continued.h5
           --out data/full/benchmarks/exact_jacobian_probe.json

The state is the final one of --evolve (Delta = 0.97, Bo = 490, t = 2).  X = [r; z] are
the grid values, V(X) the grid velocity with the tension solved (tether.evolve.frame.Frame).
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

Measured and written to OUT.json (a line per item on stderr):

1. Translation invariance: V does not change when the shape is shifted along z, so
   max |M e_z| should vanish for each Jacobian M (e_z: the uniform shift of every node).
2. The eigenvalues with the largest real part of W, J_ex and the banded ones, and where the
   eigenvector peaks (r, z of the node, share of the normal component).  A positive eigenvalue lam
   makes the stage matrix I - g h M singular at h = 1 / (g lam).
3. ROS2 trial steps (tether.evolve.scheme, the dense M in place of the saddle-point stage
   solve, velocities taken in the frame moving with the initial U) for M = W and
   the other Jacobians: the error estimate max |e.n| against the difference to two half steps.
4. Backward Euler solved by Newton-Krylov (GMRES on difference products of V, right-
   preconditioned by the W stage solve): Newton residual history at two step sizes.

One core, about 5 minutes at N = 352.
"""
import argparse
import sys
import time

import numpy as np
import scipy.linalg
import scipy.sparse.linalg as spla

from tether import code_version, threads
from tether.atomic import write_json_and_markdown
from tether.evolve.files import read_record
from tether.evolve.frame import Frame
from tether.evolve.mechanics import grid_velocity, kernel_derivative
from tether.evolve.scheme import ROS2
from tether.evolve.settings import EvolveError
from tether.evolve.spectral import basis

ROS_STEPS = (1.5e-3, 6e-3, 2e-2, 5e-2, 1e-1, 3e-1)
NEWTON_STEPS = (3e-3, 3e-2)
BANDS = (5, 20)


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def banded_kernel_derivative(B, X0, Df, band, eps=1e-7):
    """K_ij = d(S_g(X) Df)_i / dX_j at fixed grid traction Df for node distance
    |i - j| <= band (rows and columns of both coordinates), else 0.  The nodes of one
    colour (j = c mod 2 band + 1) are displaced together, so the rows near node j also
    see the far field of the others of its colour; OUT.json records the resulting
    Frobenius error against the full K (seconds["K_band*_frobenius_error"])."""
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
        N = self.N
        return float(np.max(np.abs(e[:N] * self.n_r + e[N:] * self.n_z)))

    def jacobians(self):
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
        rows = []
        u0 = self.velocity(self.X0)
        for h in ROS_STEPS:
            try:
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


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--evolve", required=True)
    p.add_argument("--out", required=True)
    a = p.parse_args(argv)
    threads.limit(1)
    t_start = time.perf_counter()
    rec = read_record(a.evolve)
    probe = Probe(rec)
    out = dict(source=a.evolve, time=rec.state.t, N=probe.N, velocity=probe.U0,
               version=code_version())
    M, seconds = probe.jacobians()
    out["seconds"] = seconds
    out["translation_defect"] = {k: float(np.max(np.abs(m @ probe.shift)))
                                 for k, m in M.items()}
    out["norm2"] = {k: float(np.linalg.norm(m, 2)) for k, m in M.items()}
    log("[1] max |M e_z|: " + ", ".join(f"{k} {v:.2e}"
                                         for k, v in out["translation_defect"].items()))
    stepped = [k for k in M if k != "J_fd"]
    out["leading_eigenvalues"] = {k: probe.leading_eigenvalues(M[k]) for k in stepped}
    for k, rows in out["leading_eigenvalues"].items():
        log(f"[2] {k}: " + ", ".join(f"{r['re']:.3g}{r['im']:+.2g}i (r {r['r']:.4f}, "
                                      f"z {r['z']:.2f})" for r in rows))
    out["ros2"] = {k: probe.ros2_trials(M[k]) for k in stepped}
    for k, rows in out["ros2"].items():
        for r in rows:
            log(f"[3] {k} h {r['h']:g}: " + (f"estimate {r['estimate']:.2e}, two half steps "
                                             f"{r['two_half_steps']:.2e}" if "estimate" in r
                                             else f"failed: {r['failed']}"))
    out["backward_euler"] = [probe.backward_euler(h) for h in NEWTON_STEPS]
    for row in out["backward_euler"]:
        log(f"[4] h {row['h']:g}: normal residual " + " -> ".join(
            f"{n['normal_residual']:.1e}" for n in row["newton"])
            + f" ({row['newton'][-1]['evaluations']} velocity solves, {row['seconds']:.0f} s)")
    out["wall_seconds"] = time.perf_counter() - t_start
    write_json_and_markdown(out, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
