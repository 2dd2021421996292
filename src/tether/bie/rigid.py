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

The traction t_rig is the force per area the fluid exerts on the body (docs/theory.md,
t = -(3/2) e_z on the unit sphere); ``drag = -Int t_z dS`` (6 pi for the unit sphere).
The rigid-body velocity U of a vesicle then follows from force balance, U = -Bo V / D.
"""
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .single_layer import single_layer_matrix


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

    def solve(self, rhs, max_refinement=3):
        """Solve the deflated system for the velocity ``rhs`` = [u_r; u_z] at the nodes.

        Returns (density, steps, residual) with residual = max |S t - rhs| of the
        undeflated operator (meaningful when rhs has no normal-flux component).
        """
        rhs = np.asarray(rhs, dtype=float)

        def apply_inverse(v):
            return scipy.linalg.lu_solve(self.lu, v * self.row_scale,
                                         check_finite=False) * self.col_scale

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


def rigid_traction(mer, S=None, operator=None):
    """Traction on the rigid body of meridian ``mer`` translating with velocity e_z."""
    op = ResistanceOperator(mer, S) if operator is None else operator
    N = mer.n_nodes
    rhs = np.zeros(2 * N)
    rhs[N:] = 1.0
    t, steps, residual = op.solve(rhs)
    w = op.weights[:N]
    drag = -float(np.sum(w * t[N:]))
    null = float(np.sum(op.weights * op.normal * t) / np.sum(op.weights * np.abs(t)))
    return RigidTraction(traction_r=t[:N].reshape(mer.r.shape),
                         traction_z=t[N:].reshape(mer.r.shape), drag=drag,
                         null_component=null, residual=residual,
                         refinement_steps=steps, n_unknowns=2 * N)
