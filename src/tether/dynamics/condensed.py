r"""The collocation Jacobian solved by eliminating the panel interiors (condensation).

The collocation equations of :mod:`tether.steady.collocation` couple, on panel k, the end
values y_k, y_{k+1} and the node values Y_k only:

    node rows:  G_k Y_k - E y_k - N_k p = f_k,        G_k = I - (h_k/2) A (x) J_k,
    end rows:   y_{k+1} - y_k - W_k Y_k - Q_k p = e_k,  W_k = (h_k/2) w^T (x) J_k,

(J_k the node Jacobians dF/dy, N_k and Q_k the parameter columns, E the column of identity
blocks).  Eliminating Y_k panel by panel leaves the end recursion

    y_{k+1} - Phi_k y_k - Psi_k p = e_k + W_k G_k^-1 f_k,
    Phi_k = I + W_k G_k^-1 E,  Psi_k = Q_k + W_k G_k^-1 N_k,

which with the boundary conditions is a dense system of size (P + 1) m + q (a few hundred
unknowns) for the end values and parameters; the node values follow panel by panel.  This
is the multiple-shooting structure of the collocation method: the end values carry the
global coupling, and no solution mode is propagated across more than one panel (a tether
of radius r has bending modes growing like exp(s / r)).

The two pole panels keep their node values in the global system: the node Jacobians carry
1/r there, and eliminating them locally loses digits that the Newton matrix of a long
time step (whose traction Schur complement has a condition number ~1e7) cannot spare.

It solves the same linear system as a sparse LU of the whole Jacobian, at a fraction of the
cost for many right-hand sides that live on single panels (the traction columns of the
time step's Newton matrix, :mod:`tether.dynamics.step`): 2M such columns cost one dense
solve of the end system and small products, where a sparse LU needs 2M triangular solves.
"""
import numpy as np
import scipy.linalg

from ..bie.quadrature import gauss_legendre
from ..steady.collocation import integration_matrix


class CondensedJacobian:
    """Factorisation of the collocation Jacobian d(residual)/dX of a layout with node
    Jacobians ``JF`` (P, n, m, m) and parameter Jacobians ``dFdp`` (P, n, m, q), and the
    boundary rows ``bc`` = (row, end, component, value) entries (end 0: the front panel end,
    -1: the rear) that follow the collocation rows.

    The two pole panels are not eliminated: there the node Jacobians carry 1/r (r -> 0 at
    the poles), their blocks G_k are ill-conditioned, and their node values join the end
    values in the global system (of size (P + 1) m + 2 n m + q)."""

    def __init__(self, layout, JF, dFdp, bc):
        self.layout = lay = layout
        mesh = lay.mesh
        P, n, m, q = mesh.n_panels, mesh.n, lay.m, lay.q
        self.P, self.n, self.m, self.q = P, n, m, q
        A = integration_matrix(n)
        _, w = gauss_legendre(n)
        self._JF, self._dFdp, self._A, self._w, self._bc = JF, dFdp, A, w, list(bc)
        G, E, Np, W, Qp = self._panel_blocks(0.5 * mesh.h, A, w, JF, dFdp)
        self.kept = [0, P - 1] if P > 1 else [0]
        self.elim = np.array([k for k in range(P) if k not in self.kept], dtype=int)
        Phi, Psi = self._eliminate(G, E, Np, W, Qp)
        K = self._global_matrix(G, E, Np, W, Qp, Phi, Psi, bc)
        self.K_lu = _EquilibratedLU(K)
        self.size = len(K)

    def _panel_blocks(self, half, A, w, JF, dFdp):
        """Each panel's blocks: G_k (P, nm, nm), rows (i, a), columns (j, b); E (nm, m);
        N_k (P, nm, q); W_k (P, m, nm); Q_k (P, m, q)."""
        P, n, m, q = self.P, self.n, self.m, self.q
        nm = n * m
        G = -half[:, None, None, None, None] * A[None, :, None, :, None] * \
            JF[:, None, :, :, :].transpose(0, 1, 3, 2, 4)
        G = G.reshape(P, nm, nm) + np.eye(nm)[None]
        E = np.tile(np.eye(m), (n, 1))                                     # (nm, m)
        Np = (half[:, None, None, None] * np.einsum("ij,kjcq->kicq", A, dFdp)).reshape(
            P, nm, q)
        W = (half[:, None, None, None] * w[None, :, None, None] * JF).transpose(
            0, 2, 1, 3).reshape(P, m, nm)
        Qp = half[:, None, None] * np.einsum("j,kjcq->kcq", w, dFdp)
        return G, E, Np, W, Qp

    def _eliminate(self, G, E, Np, W, Qp):
        """Eliminate the interior panels' node values: their end recursions
        y_{k+1} = Phi_k y_k + Psi_k p, (Phi, Psi)."""
        P, nm, m = self.P, self.n * self.m, self.m
        # explicit inverses of the equilibrated interior blocks: every later solve is one
        # batched product instead of P triangular solves (the refinement of solve()
        # recovers what the inverse loses)
        self.G_inv = np.zeros((P, nm, nm))
        for k in self.elim:
            self.G_inv[k] = _EquilibratedLU(G[k]).inverse()
        rhs = np.concatenate([np.broadcast_to(E, (P, nm, m)), Np], axis=2)   # (P, nm, m+q)
        GiEN = self.G_inv @ rhs
        self.GiE, self.GiN = GiEN[..., :m], GiEN[..., m:]
        self.W = W
        Phi = np.eye(m)[None] + W @ self.GiE
        Psi = Qp + W @ self.GiN
        return Phi, Psi

    def _global_matrix(self, G, E, Np, W, Qp, Phi, Psi, bc):
        """The global system: unknowns (y_0 .. y_P, Y of the kept panels, p); rows: the
        recursions of the eliminated panels, node and end rows of the kept ones, BCs."""
        P, nm, m, q = self.P, self.n * self.m, self.m, self.q
        n_ends = (P + 1) * m
        self.kept_col = {k: n_ends + i * nm for i, k in enumerate(self.kept)}
        self.p_col = n_ends + len(self.kept) * nm
        size = self.p_col + q
        K = np.zeros((size, size))
        self.end_row, self.node_row = {}, {}
        row = 0
        for k in range(P):
            yk, yk1 = k * m, (k + 1) * m
            if k in self.kept:
                c = self.kept_col[k]
                self.node_row[k] = row
                K[row:row + nm, c:c + nm] = G[k]
                K[row:row + nm, yk:yk + m] = -E
                K[row:row + nm, self.p_col:] = -Np[k]
                row += nm
                self.end_row[k] = row
                K[row:row + m, yk1:yk1 + m] = np.eye(m)
                K[row:row + m, yk:yk + m] = -np.eye(m)
                K[row:row + m, c:c + nm] = -W[k]
                K[row:row + m, self.p_col:] = -Qp[k]
            else:
                self.end_row[k] = row
                K[row:row + m, yk1:yk1 + m] = np.eye(m)
                K[row:row + m, yk:yk + m] = -Phi[k]
                K[row:row + m, self.p_col:] = -Psi[k]
            row += m
        self.bc_row = row
        self.n_bc = size - row
        for r_, end, comp, value in bc:
            K[row + r_, (0 if end == 0 else P) * m + comp] += value
        return K

    # -- right-hand sides
    def _split_rhs(self, R):
        """Collocation rows (P, n+1, m, c) and BC rows (n_bc, c) of R (size, c)."""
        lay = self.layout
        P, n, m = self.P, self.n, self.m
        body = R[:lay.n_colloc].reshape(P, n + 1, m, -1)
        return body, R[lay.n_colloc:]

    def apply(self, X):
        """J X for X (size,) or (size, c)."""
        vec = X.ndim == 1
        X = X.reshape(len(X), -1)
        lay = self.layout
        P, n, m = self.P, self.n, self.m
        c = X.shape[1]
        body = X[:P * (n + 1) * m].reshape(P, n + 1, m, c)
        ends = np.concatenate([body[:, 0], X[P * (n + 1) * m:lay.n_state].reshape(1, m, c)])
        Y = body[:, 1:]
        p = X[lay.n_state:]
        dG = np.einsum("knab,knbc->knac", self._JF, Y) + np.einsum("knaq,qc->knac",
                                                                  self._dFdp, p)
        half = 0.5 * self.layout.mesh.h[:, None, None, None]
        node = Y - ends[:-1, None] - half * np.einsum("ij,kjac->kiac", self._A, dG)
        end = ends[1:] - ends[:-1] - half[:, 0] * np.einsum("j,kjac->kac", self._w, dG)
        out = np.concatenate([np.concatenate([node, end[:, None]], axis=1).reshape(-1, c),
                              np.zeros((self.n_bc, c))])
        for row, e, comp, value in self._bc:
            out[lay.n_colloc + row] += value * ends[0 if e == 0 else P, comp]
        return out[:, 0] if vec else out

    def solve(self, R, refinements=1):
        """X with J X = R, for R (size,) or (size, c), with iterative refinement against
        :meth:`apply`."""
        X = self._solve(R)
        for _ in range(refinements):
            X = X + self._solve(R - self.apply(X))
        return X

    def _global_rhs(self, f, e, bc):
        """The global system's right-hand side from node rows f (P, nm, c), end rows
        e (P, m, c) and BC rows, with G^-1 f of the eliminated panels."""
        nm = self.n * self.m
        c = f.shape[-1]
        Gif = self.G_inv @ f                                             # (P, nm, c)
        rhs = np.zeros((self.size, c))
        for k in range(self.P):
            er = self.end_row[k]
            if k in self.kept:
                nr = self.node_row[k]
                rhs[nr:nr + nm] = f[k]
                rhs[er:er + self.m] = e[k]
            else:
                rhs[er:er + self.m] = e[k] + self.W[k] @ Gif[k]
        rhs[self.bc_row:] = bc
        return rhs, Gif

    def _global_solution(self, sol):
        P, m, nm = self.P, self.m, self.n * self.m
        ends = sol[:(P + 1) * m].reshape(P + 1, m, -1)
        kept = {k: sol[self.kept_col[k]:self.kept_col[k] + nm] for k in self.kept}
        return ends, kept, sol[self.p_col:]

    def _solve(self, R):
        vec = R.ndim == 1
        R = R.reshape(len(R), -1)
        body, bc = self._split_rhs(R)
        P, n, m = self.P, self.n, self.m
        f = body[:, :n].reshape(P, n * m, -1)
        rhs, Gif = self._global_rhs(f, body[:, n], bc)
        ends, kept, p = self._global_solution(self.K_lu.solve(rhs))
        Y = Gif + self.GiE @ ends[:-1] + self.GiN @ p[None]              # (P, nm, c)
        for k, Yk in kept.items():
            Y[k] = Yk
        c = Y.shape[-1]
        out = np.concatenate([np.concatenate([ends[:-1][:, None], Y.reshape(P, n, m, c)],
                                             axis=1).reshape(P * (n + 1) * m, c),
                              ends[-1], p], axis=0)
        return out[:, 0] if vec else out

    def node_response(self, f_nodes, f_ends, components, with_params=False):
        """Node values of ``components`` for right-hand sides that each live on one
        panel: ``f_nodes`` (P, n, m, c) and ``f_ends`` (P, m, c) are panel k's node and end
        rows of its own c columns.  Returns (P, n, len(components), P c): the solution's
        node values, columns ordered panel by panel (only these rows are formed: the
        full solution of 2M columns would cost more than everything else); with
        ``with_params`` also the parameters' rows (q, P c)."""
        P, n, m = self.P, self.n, self.m
        nm = n * m
        c = f_nodes.shape[-1]
        f = f_nodes.reshape(P, nm, c)
        Gif = self.G_inv @ f                                             # (P, nm, c)
        rhs = np.zeros((self.size, P * c))
        for k in range(P):
            cols = slice(k * c, (k + 1) * c)
            er = self.end_row[k]
            if k in self.kept:
                nr = self.node_row[k]
                rhs[nr:nr + nm, cols] = f[k]
                rhs[er:er + m, cols] = f_ends[k]
            else:
                rhs[er:er + m, cols] = f_ends[k] + self.W[k] @ Gif[k]
        ends, kept, p = self._global_solution(self.K_lu.solve(rhs))
        comps = np.asarray(components)
        rows = (np.arange(n)[:, None] * m + comps[None, :]).ravel()
        out = self.GiE[:, rows] @ ends[:-1] + self.GiN[:, rows] @ p[None]
        for k in range(P):
            if k in self.kept:
                out[k] = kept[k][rows]
            else:
                out[k, :, k * c:(k + 1) * c] += Gif[k][rows]
        out = out.reshape(P, n, len(comps), P * c)
        return (out, p) if with_params else out


class _EquilibratedLU:
    """LU with partial pivoting of a row- and column-equilibrated matrix (the unknowns
    span r ~ 1e-2 to gamma ~ 1e4, and the rows likewise)."""

    def __init__(self, K):
        self.row = 1.0 / np.maximum(np.max(np.abs(K), axis=1), 1e-300)
        Kr = K * self.row[:, None]
        self.col = 1.0 / np.maximum(np.max(np.abs(Kr), axis=0), 1e-300)
        self.lu = scipy.linalg.lu_factor(Kr * self.col[None, :], check_finite=False)

    def solve(self, rhs):
        scale_r = self.row.reshape((-1,) + (1,) * (rhs.ndim - 1))
        scale_c = self.col.reshape((-1,) + (1,) * (rhs.ndim - 1))
        return scipy.linalg.lu_solve(self.lu, rhs * scale_r, check_finite=False) * scale_c

    def inverse(self):
        return self.solve(np.eye(len(self.row)))
